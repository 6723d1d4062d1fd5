"""docs/performance.md, the whole page, rendered from a results.json (`bench.py --table`).

The page is the method and the items (fixed text), the machine and one table row per
figure and ratio (from the results), and the analysis of the missed targets, written by
hand for the run of ANALYSED_RUN: a page rendered from a later run says so above it.
Regenerate the page with

    python benchmarks/bench.py --table > docs/performance.md

tests/test_bench_quick.py checks that the committed page is what this module renders
from the committed benchmarks/results.json.
"""

from __future__ import annotations

from bench_common import Record

REGENERATE = "python benchmarks/bench.py --table > docs/performance.md"
# The run whose figures the hand-written analysis (ANALYSIS) quotes.
ANALYSED_RUN = "2026-12-14T17:19:20+00:00"

HEADER = f"""# Performance

<!-- Generated from benchmarks/results.json by benchmarks/bench_table.py; do not edit.
tests/test_bench_quick.py fails when this file is not what the generator writes. -->

This page is generated from the committed `benchmarks/results.json` by

```sh
{REGENERATE}
```

(`benchmarks/bench_table.py` renders it). To change it, edit that module, or measure again
with `python benchmarks/bench.py`, then regenerate.

## How it is measured

`python benchmarks/bench.py` (about 3 min on 2 cores with the warp extra installed, its
item included) measures the harness beside the engines it checks, in one
run; it is a benchmark, not a timed test. Compared variants run in the same rounds, in
alternating order, and every figure is the median over rounds (the machine is shared);
ratios are ratios of medians. Each item also checks that the paths it compares
computed the same numbers, exactly or within a commented tolerance, and prints that
("same numbers: ... ok"). `--quick` runs every item at reduced size (about 10 s;
`tests/test_bench_quick.py` runs it and checks the JSON); `--table` prints this page from
`benchmarks/results.json` (or `--out FILE`), where every figure is written with its min,
max and count.

## The items

- **simulation**: the Example 3A stage (`plan.midpoint_controls`, then
  `mujoco_sim.simulate`: model, MjData, one `mujoco.rollout`, the site recomputed per step)
  against `mujoco.rollout` alone over the same controls (its model, MjData and initial
  state made outside the timing), and the naive `mj_step` loop with the torque computed in
  Python each step.
- **torques**: `closed_form.torques` over 10^6 random states (θ in [−π, π], ω in [−5, 5]
  rad/s, α in [−10, 10] rad/s²), in one call and in blocks of 8192, against one `pin.rnea`
  call per state.
- **cross-check**: 10^5 states through each engine's best batching from Python against its
  plain loop: `pinocchio.rneaInParallel` over a `ModelPool`, and for MuJoCo, which has no
  batched `mj_inverse` in 4.0 (`mujoco.rollout` and the new `mujoco.batch` step, run forward
  stages, Jacobians and rays, nothing inverse), Python threads with one MjData each and
  `mujoco.batch`'s threaded forward stages giving τ = M q̈ + qfrc_bias − qfrc_passive (what
  `mj_inverse` computes without constraints; equal to it bit for bit here).
- **end to end**: `python -m validate example3a` (report included) against the import floor
  `python -c "import mujoco, pinocchio, matplotlib"`, each in a fresh process, plus each
  phase of the run; and, in the same interleaved rounds, example3a and its phases as a
  baseline tree ran them (`--baseline REV`, by default the tree before issue 21's item 9,
  exported by `git archive` and imported through `PYTHONPATH`), so that the report's
  drawing is compared with the baseline's side by side (`*_baseline` figures).
- **convergence**: `python -m validate convergence` and the study alone.
- **cross-check cost**: `python -m validate crosscheck --erd talos_reduced --states 20000`
  (a fresh process) and `crosscheck.run` in the benchmark's process, against one plain
  Python pass over the same states (one MjData, `mj_inverse` state by state, then
  `pin.rnea` state by state), whose largest gap must be the cross-check's bit for bit;
  and the whole `crosscheck --erd all` sweep at the default 1000 states, in a fresh
  process.
- **warp** (needs the warp extra, `pip install '.[warp]'`; without it the item is recorded
  as skipped, with a note, and `bench.py --only warp` measures it later): MuJoCo Warp
  (float32) on Warp's device, here the CPU, against MuJoCo C on Example 3A's controls at
  dt = 1 ms: `mujoco_sim.simulate` (one `mujoco.rollout`) over the whole run, against
  `mujoco_warp.simulate` with one world and `simulate_batch` with 16 and 64 worlds over its
  first 100 steps, per step and, batched, per world-step (each call's fixed costs
  included); the batched worlds must compute the one world's states bit for bit. Untimed,
  float32's numbers: the max end-effector error at dt = 4, 2 and 1 ms in both engines, and
  `mjw.inverse` against `mj_inverse` on the run's states (within the harness's float32
  torque bound). See [engines.md](engines.md).

## The figures

"""


def _number(x: float) -> str:
    """Four significant digits; powers of ten outside [0.01, 10^4)."""
    if x == 0:
        return "0"
    if 1e-2 <= abs(x) < 1e3:
        return f"{x:.4g}"
    if 1e3 <= abs(x) < 1e4:
        return f"{x:.0f}"
    mantissa, exponent = f"{x:.3e}".split("e")
    return f"{float(mantissa):.4g}e{int(exponent)}"


def _targets_by_name(item: Record) -> dict[str, Record]:
    return {t["what"].split(" [")[0]: t for t in item.get("targets", [])}


def _verdict(t: Record | None) -> str:
    if t is None:
        return ""
    limit = f"{t['sense']} {_number(t['limit'])}"
    return f"{limit}: met" if t["met"] else f"{limit}: **missed by {t['missed_by']}%**"


def markdown(results: Record) -> str:
    """Machine and date, then one row per figure and ratio, with each target's verdict."""
    m = results["machine"]
    lines = [
        f"Measured {m['date']} on {m['nproc']} x {m['cpu']} ({m['platform']}), Python "
        f"{m['python']}, numpy {m['numpy']}, mujoco {m['mujoco']}, pin {m['pin']}, "
        f"matplotlib {m['matplotlib']}; OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE']}, "
        f"PYTHONDONTWRITEBYTECODE={m.get('PYTHONDONTWRITEBYTECODE')}; "
        f"load average {m['loadavg_at_start'][0]} at the start, "
        f"{m['loadavg_at_end'][0]} at the end. Medians of interleaved rounds.",
    ]
    for name, item in results["items"].items():
        if "measured" in item:
            again = item["measured"]
            lines.append(
                f"Item {name} measured on its own, {again['date']} (`bench.py --only "
                f"{name}`; load average {again['loadavg_at_start'][0]} at its start, "
                f"{again['loadavg_at_end'][0]} at its end)."
            )
    for name, item in results["items"].items():
        if item.get("available") is False:
            lines.append(f"Item {name} not measured: {'; '.join(item['notes'])}.")
    lines += ["", "| item | figure | median | target |", "|---|---|---|---|"]
    for name, item in results["items"].items():
        targets = _targets_by_name(item)
        for key, f in item["figures"].items():
            lines.append(
                f"| {name} | {key} | {_number(f['value'])} {f['unit']} | "
                f"{_verdict(targets.get(key))} |"
            )
        by_of = {t["what"]: t for t in item.get("targets", [])}
        for key, r in item["ratios"].items():
            lines.append(
                f"| {name} | {key} = {r['of']} | {_number(r['value'])} | "
                f"{_verdict(by_of.get(r['of']))} |"
            )
    for name, item in results["items"].items():
        if "float32" in item:
            lines += ["", *_float32(name, item["float32"])]
    return "\n".join(lines)


def _float32(name: str, f32: Record) -> list[str]:
    """Item `name`'s float32 numbers: the errors per dt in both engines, the inverse gap."""
    lines = [
        f"Float32's numbers (item {name}, untimed):",
        "",
        "| dt | MuJoCo C, max EE error | MuJoCo Warp, max EE error |",
        "|---|---|---|",
    ]
    rows = zip(
        f32["dts_s"], f32["mujoco_c_max_ee_error_m"], f32["warp_max_ee_error_m"], strict=True
    )
    lines += [f"| {1e3 * dt:g} ms | {_number(c)} m | {_number(w)} m |" for dt, c, w in rows]
    lines += [
        "",
        f"`mjw.inverse` against `mj_inverse` over {f32['inverse_states']} states: max "
        f"{_number(f32['inverse_max_abs_diff_n_m'])} N·m on torques up to "
        f"{_number(f32['inverse_max_abs_torque_n_m'])} N·m.",
    ]
    return lines


ANALYSIS = """## Where a target is missed

Written by hand for the run of {analysed}. That run measured the harness before its
reorganisation into layers (the import profile in `results.json` names the old modules,
such as `validate.report.html`); the module names below are today's.

- **Simulation, 1.36 against ≤ 1.3 (missed by 4 %).** The stage costs 2.7 ms more than
  rollout's 7.6 ms: 0.8 ms for the controls (path, inverse kinematics, (2.13), (2.14),
  (3.14), (3.21) at 1000 midpoints: dozens of numpy calls on small arrays), 1.1 ms for
  the site recomputation (one `mj_kinematics` per state from Python, of which MuJoCo's own
  work is 0.4 ms) and 0.65 ms for a new MjData (the bindings' cost; it does not depend on
  the arena's size). This work removed a second MjData for the site loop, a third for
  the initial state, and the model copy when dt and integrator already match (results
  bit for bit the same, `tests/test_speed_edits.py`). What is left is the site loop: a
  `framepos` sensor on the `end_effector` site, added when the model is loaded, makes
  `rollout` return the site of every state but the last as sensor data, bit for bit the
  recomputed one (checked); in a trial the stage measured 1.22. Not done, because it
  changes the model `mujoco_arm.load` hands every caller (one sensor more). At coarse
  steps the fixed costs dominate: with `--quick`'s dt = 10 ms (100 steps) the ratio is
  about 3.
- **Torques, 7.2e6 states/s in one call (missed by 28 %); 9.6e6 in blocks of 8192 states
  (missed by 4 %).** The four float64 sines and cosines per state run at 1.5e7 states/s
  alone (`trig_floor_one_call`), half the one-call time: numpy evaluates float64 sin and
  cos with the C library, not SIMD, for accuracy. The other half is some forty elementwise
  passes over arrays of 10^6 elements (8 MB each), bound by memory, which the blocks keep
  in cache (results identical). Two Python threads over the blocks, tried, gained nothing
  (the GIL between short ufunc calls). Against the one-`pin.rnea`-per-state loop the
  closed form is 9.4 times faster.
- **End to end, measured again on its own (2026-12-21, load average 3.8 at its start and
  2.4 at its end: other sessions shared the 2 cores), side by side with the tree before
  issue 21's item 9 (`a9ff43f`) in the same rounds.** Drawing the run page
  (`phase_report_draw`) took 0.17 s against the baseline's 0.91 s: 0.18 of it (target
  ≤ 1/3, met; a run at load 7 gave 0.25 against 1.86 s, 0.14). Where the baseline's
  time went, profiled in one process (0.93 s): the seven figures 0.78 s, fifteen
  matplotlib axes at about 50 ms each (under cProfile: creating 255 tick objects 0.25 s,
  placing the titles clear of the top axis 0.38 s, text layout 0.24 s); rendering the
  template 0.10 s, compiling it 0.035 s, provenance (git) 0.016 s. No mathtext was used
  (the labels are plain Unicode, text kept as text with `svg.fonttype: none`) and no
  figure was drawn that the page does not show. matplotlib itself could not reach a
  third: one bare axes with two lines costs 39 ms to draw, so fifteen cost 0.5 s. The
  run page's figures are now written directly as SVG (`render/svgplot.py`,
  `render/svgdraw.py`: the subset of matplotlib's Axes they call, lines simplified
  within 1/9 pt as matplotlib's were), all eight with the new animation in about 0.06 s,
  and the page no longer imports `matplotlib.figure` or its SVG backend
  (`phase_import_report_modules` 0.42 s in the baseline, 0 now). The bench checks that
  drawing the page loads no `matplotlib.figure`, and that every figure id and caption of
  the baseline's page is on today's word for word. What is left of the draw, in one
  process: compiling the template 0.05 s, the figures 0.06 s, rendering 0.04 s,
  provenance 0.015 s. The page is 188 kB (the baseline's 344 kB).
  `example3a` took 1.33 s against the baseline's 2.55 s (0.52): 2.70 times the import
  floor (0.49 s), against the baseline's 5.18 times in the same rounds; the target of
  2.5 is missed by 8 %. What remains is importing the harness with numpy, MuJoCo and
  Pinocchio (0.59 s, the floor's own libraries and 0.1 s more), `pipeline.run` 0.39 s
  (most of it the verification depth's quick convergence study) and the JSON 0.08 s.
- **Cross-check** has no target: `rneaInParallel` on 2 threads is 7.0 times the Python
  loop (1.6 times its own 1-thread speed, results identical), `mujoco.batch` 3.0 times
  `mj_inverse`'s loop, and Python threads around `mj_inverse` 0.6 times, slower than one
  thread: each call is about 2 µs, and handing the GIL over costs more than it frees.
- **Convergence**, 1.22 s for the whole command (target ≤ 2 s, met), 0.72 s of it the
  study (every integrator and dt); a second run gave 1.30 s.

A second full run, minutes later, gave 1.37 (simulation), 7.2e6 and 1.0e7 states/s
(torques), 4.1 and 2.15 s (end to end): the figures above move by a few per cent between
runs, the end-to-end ratio by about 10 %.
"""

STALE = """**The table above is from the run of {date}, the analysis below from the run of
{analysed}: its figures are not this table's. Re-read it against the table, and update
`ANALYSIS` and `ANALYSED_RUN` in `benchmarks/bench_table.py`.**

"""


def page(results: Record) -> str:
    """The whole of docs/performance.md: method, items, the table, the analysis."""
    date = results["machine"]["date"]
    stale = "" if date == ANALYSED_RUN else STALE.format(date=date, analysed=ANALYSED_RUN)
    return HEADER + markdown(results) + "\n\n" + stale + ANALYSIS.format(analysed=ANALYSED_RUN)
