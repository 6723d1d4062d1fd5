"""Performance of the harness against the engines it checks; not a timed test.

    python benchmarks/bench.py            full sizes, about 3 min on 2 cores (+1 min: warp)
    python benchmarks/bench.py --quick    every item at reduced size, about 10 s
    python benchmarks/bench.py --table    docs/performance.md from benchmarks/results.json
    python benchmarks/bench.py --only crosscheck_cost
                                          measure one item again, into results.json

Measures, side by side in one run, and prints each figure and ratio:

1. simulation: the Example 3A simulation stage vs `mujoco.rollout` alone (target
   ratio <= 1.3), and the naive per-step Python loop;
2. torques: vectorised (3.14)/(3.21) over 10^6 states vs one `pin.rnea` per state
   (target >= 1e7 states/s for the closed form);
3. cross-check: RNEA and mj_inverse over 10^5 states, each engine's best batching
   from Python vs its plain loop;
4. end to end: `python -m validate example3a` vs the import floor (target ratio <= 2.5
   and under 3 s), and side by side with a baseline tree (--baseline REV) the report's
   drawing (target: a third of the baseline's);
5. convergence: the convergence study's wall time (target <= 2 s);
6. cross-check cost: `crosscheck --erd talos_reduced --states 20000` vs one plain
   `mj_inverse` + `pin.rnea` pass over the same states (target ratio <= 2), and the
   whole `crosscheck --erd all` sweep (target <= 3 min);
7. warp: MuJoCo Warp's cost per step on its device (one world; 16 and 64 worlds per
   world-step) vs MuJoCo C's `mujoco.rollout`, and float32's numbers: the max end-effector
   error at dt = 4, 2, 1 ms in both engines, `mjw.inverse` vs `mj_inverse`. Needs the
   warp extra; without it the item is recorded as skipped, with a note;
8. track: `python -m validate track ur5_robot` vs the import floor (target ratio <= 3),
   with its phases (the inverse kinematics' share of the pipeline, the page).

Each item also checks that the paths it compares computed the same numbers. Figures
go to benchmarks/results.json (or --out); quick runs are marked "quick": true. With
--only, the named items are measured again and replace theirs in the results file,
each stamped with its own "measured" machine record (the file's "machine" stays that
of the run that measured the rest).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import bench_common
import bench_crosscheck
import bench_dynamics
import bench_engines
import bench_process
import bench_simulation
import bench_table
import bench_track

SCHEMA = "validate-bench/1"
DEFAULT_OUT = Path(__file__).resolve().parent / "results.json"
# (rounds or runs, states) per item: full sizes, then --quick.
SIZES = {
    "full": {"sim_rounds": 15, "torque_states": 10**6, "torque_rounds": 3,
             "cross_states": 10**5, "cross_rounds": 5, "process_runs": 7,
             "cost_states": 20_000, "cost_rounds": 5, "sweep_states": 1000,
             "warp_rounds": 5, "warp_steps": 100},
    "quick": {"sim_rounds": 3, "torque_states": 10**4, "torque_rounds": 2,
              "cross_states": 10**3, "cross_rounds": 2, "process_runs": 1,
              "cost_states": 2000, "cost_rounds": 1, "sweep_states": 10,
              "warp_rounds": 1, "warp_steps": 10},
}  # fmt: skip
ITEMS = (
    "simulation", "torques", "cross_check", "end_to_end", "convergence", "crosscheck_cost", "warp",
    "track",
)  # fmt: skip


def measure(name: str, size: dict[str, int], *, quick: bool, baseline: str | None = None) -> dict:
    """One item at the given sizes."""
    if name == "simulation":
        return bench_simulation.run(quick=quick, rounds=size["sim_rounds"])
    if name == "torques":
        return bench_dynamics.torques(n=size["torque_states"], rounds=size["torque_rounds"])
    if name == "cross_check":
        return bench_dynamics.cross_check(n=size["cross_states"], rounds=size["cross_rounds"])
    if name == "end_to_end":
        return bench_process.end_to_end(runs=size["process_runs"], baseline=baseline)
    if name == "convergence":
        return bench_process.convergence(runs=size["process_runs"])
    if name == "warp":
        return bench_engines.run(quick=quick, rounds=size["warp_rounds"], steps=size["warp_steps"])
    if name == "track":
        return bench_track.end_to_end(runs=size["process_runs"])
    return bench_crosscheck.cost(
        n=size["cost_states"], rounds=size["cost_rounds"], sweep_states=size["sweep_states"]
    )


def run_all(*, quick: bool, baseline: str | None) -> dict:
    """Every item, in the order of the issue; the end-to-end items, then Warp's, last."""
    size = SIZES["quick" if quick else "full"]
    machine = bench_common.machine()
    started = time.perf_counter()
    items = {name: measure(name, size, quick=quick, baseline=baseline) for name in ITEMS}
    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    machine["loadavg_at_end"] = [round(x, 2) for x in load]
    return {
        "schema": SCHEMA,
        "quick": quick,
        "machine": machine,
        "wall_s": round(time.perf_counter() - started, 1),
        "items": items,
    }


def run_only(names: list[str], results: dict, baseline: str | None) -> dict:
    """The named items measured again at the results' sizes, each with its own stamp."""
    size = SIZES["quick" if results["quick"] else "full"]
    items = dict(results["items"])
    for name in names:
        machine = bench_common.machine()
        item = measure(name, size, quick=results["quick"], baseline=baseline)
        load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
        machine["loadavg_at_end"] = [round(x, 2) for x in load]
        items[name] = {**item, "measured": machine}
    # The items in ITEMS order, whatever order the file had them in.
    return {**results, "items": {n: items[n] for n in ITEMS if n in items}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="reduced sizes, a few seconds")
    parser.add_argument(
        "--out", type=Path, default=None, help=f"results file (default: {DEFAULT_OUT})"
    )
    parser.add_argument(
        "--table",
        action="store_true",
        help="measure nothing: print docs/performance.md, rendered from the results file",
    )
    parser.add_argument(
        "--only",
        action="append",
        choices=ITEMS,
        help="measure only this item (repeatable) and replace it in the results file",
    )
    parser.add_argument(
        "--baseline",
        default=None,
        help="git revision whose example3a (and its phases) the end-to-end item measures "
        f"side by side; 'none' for none (default: {bench_process.BASELINE_REV}, none with "
        "--quick)",
    )
    args = parser.parse_args(argv)
    baseline = args.baseline or (None if args.quick else bench_process.BASELINE_REV)
    baseline = None if baseline == "none" else baseline
    out = args.out if args.out is not None else DEFAULT_OUT
    if args.table:
        sys.stdout.write(bench_table.page(json.loads(out.read_text(encoding="utf-8"))))
        return 0
    started = time.perf_counter()
    if args.only:
        results = run_only(args.only, json.loads(out.read_text(encoding="utf-8")), baseline)
    else:
        results = run_all(quick=args.quick, baseline=baseline)
    print(f"machine: {json.dumps(results['machine'])}")
    for name, item in results["items"].items():
        if not args.only or name in args.only:
            bench_common.print_item(name, item)
    out.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    failed = [
        f"{name}: {c['what']}"
        for name, item in results["items"].items()
        for c in item.get("consistency", [])
        if not c["passed"]
    ]
    print(f"\nwrote {out} ({time.perf_counter() - started:.1f} s)")
    if failed:
        print("compared paths disagree: " + "; ".join(failed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
