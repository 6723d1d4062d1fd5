"""`benchmarks/bench.py --quick` runs every item and writes well-formed results.

Not a timing assertion (benchmarks are not timed tests): the test checks that every
figure is there, finite and positive, that each target has a verdict, and that the
compared paths computed the same numbers.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
from helpers import ROOT

from validate.__main__ import build_parser
from validate.engines import mujoco_warp

BENCH = ROOT / "benchmarks" / "bench.py"
# Every figure of every item, named here rather than read from the output, so that a
# figure the benchmark stops producing fails the test.
FIGURES = {
    "simulation": {
        "harness_stage",
        "rollout_alone",
        "naive_python_loop",
        "harness_part_controls",
        "harness_part_site_recomputation",
        "harness_stage_per_step",
        "rollout_alone_per_step",
        "naive_python_loop_per_step",
    },
    "torques": {
        "analytic_one_call",
        "analytic_in_blocks",
        "pin_rnea_python_loop",
        "trig_floor_one_call",
        "analytic_one_call_time",
        "pin_rnea_python_loop_time",
    },
    "cross_check": {
        "pin_rnea_loop",
        "pin_rneaInParallel_1_thread",
        "pin_rneaInParallel_all_threads",
        "mj_inverse_loop",
        "mj_inverse_loop_views_once",
        "mj_inverse_python_threads",
        "mujoco_batch_forward_all_threads",
    },
    "end_to_end": {"import_floor", "example3a"},
    "convergence": {"convergence", "import_floor", "study_in_process"},
    "crosscheck_cost": {
        "plain_pass",
        "crosscheck_in_process",
        "crosscheck_command",
        "sweep_command",
    },
    "track": {"import_floor", "track", "track_no_report", "phase_inverse_kinematics"},
    "warp": {
        "mujoco_c_per_step",
        "warp_1_world_per_step",
        "warp_16_worlds_per_step",
        "warp_64_worlds_per_step",
        "warp_16_worlds_per_world_step",
        "warp_64_worlds_per_world_step",
    },
}
RATIOS = {
    "simulation": {
        "harness_over_rollout",
        "harness_over_rollout_fastest",
        "naive_over_rollout",
        "naive_over_harness",
    },
    "torques": {"analytic_over_rnea_loop", "trig_share_of_one_call", "blocks_over_one_call"},
    "cross_check": {"pin_speedup", "pin_thread_scaling", "mujoco_speedup"},
    "end_to_end": {"example3a_over_floor"},
    "convergence": {"convergence_over_floor", "study_share"},
    "crosscheck_cost": {"command_over_plain_pass", "in_process_over_plain_pass"},
    "track": {"track_over_floor", "report_share", "inverse_kinematics_share"},
    "warp": {
        "warp_1_world_over_mujoco_c",
        "warp_16_worlds_over_mujoco_c",
        "warp_64_worlds_over_mujoco_c",
        "warp_16_worlds_over_1_world",
        "warp_64_worlds_over_1_world",
    },
}


def _subcommands() -> set[str]:
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return set(action.choices)


@pytest.mark.slow
def test_quick_benchmark_writes_every_figure(tmp_path) -> None:
    out = tmp_path / "results.json"
    done = subprocess.run(
        [sys.executable, str(BENCH), "--quick", "--out", str(out)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    results = json.loads(out.read_text("utf-8"))
    assert results["schema"] == "validate-bench/1"
    assert results["quick"] is True
    for key in ("date", "nproc", "cpu", "python", "numpy", "mujoco", "pin"):
        assert results["machine"][key], key
    items = results["items"]
    assert set(items) == set(FIGURES)
    # The study is timed exactly when the CLI has it.
    assert items["convergence"]["available"] is ("convergence" in _subcommands())
    # The warp item runs exactly when the warp extra is installed (this interpreter's).
    assert items["warp"]["available"] is mujoco_warp.available()
    if mujoco_warp.available():
        f32 = items["warp"]["float32"]
        assert len(f32["dts_s"]) == len(f32["mujoco_c_max_ee_error_m"]) == 3
        for e in (*f32["mujoco_c_max_ee_error_m"], *f32["warp_max_ee_error_m"]):
            assert math.isfinite(e) and 0 < e < 1e-2, f32
    for name, item in items.items():
        if item.get("available") is False:
            assert item["notes"], f"{name}: unavailable without saying why"
            continue
        assert FIGURES[name] <= set(item["figures"]), name
        for key, f in item["figures"].items():
            assert math.isfinite(f["value"]) and f["value"] > 0, (name, key, f)
            assert f["min"] <= f["value"] <= f["max"] and f["n"] >= 1, (name, key, f)
            assert f["unit"], (name, key)
        assert RATIOS[name] <= set(item["ratios"]), name
        for key, r in item["ratios"].items():
            assert math.isfinite(r["value"]) and r["of"], (name, key, r)
            # A share of a difference of two timed commands, (a - b) / a, falls either
            # side of 0 by noise in one quick round; a ratio of two timings cannot.
            assert r["value"] > 0 or " - " in r["of"], (name, key, r)
        for t in item["targets"]:
            assert isinstance(t["met"], bool) and t["sense"] in ("<=", ">="), (name, t)
            assert (t["missed_by"] is None) is t["met"], (name, t)
        for c in item["consistency"]:
            assert c["passed"], (name, c)
            assert c["reason"], (name, c)
        # Each figure and ratio is printed.
        for key in [*item["figures"], *item["ratios"]]:
            assert key in done.stdout, (name, key)
    e2e = items["end_to_end"]
    assert e2e["size"]["report"] is ("--no-report" in _example3a_help())
    if e2e["size"]["report"]:
        assert {
            "example3a_no_report",
            "import_floor_with_report_modules",
            "phase_import_validate",
            "phase_pipeline_run",
            "phase_to_json",
            "phase_import_report_modules",
            "phase_report_draw",
        } <= set(e2e["figures"])
        assert {"report_share", "example3a_over_floor_with_report_modules"} <= set(e2e["ratios"])
        assert "example3a.html" in e2e["size"]["outputs"]

    # The table of docs/performance.md has a row for every figure and ratio.
    table = subprocess.run(
        [sys.executable, str(BENCH), "--table", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout
    for name, item in items.items():
        for key in [*item.get("figures", {}), *item.get("ratios", {})]:
            assert f"| {name} | {key} " in table, (name, key)
        if item.get("available") is False:
            assert f"Item {name} not measured: {item['notes'][0]}" in table, name
        if "float32" in item:
            assert f"Float32's numbers (item {name}, untimed)" in table, name


def test_committed_performance_page_is_what_the_generator_writes(monkeypatch) -> None:
    # docs/performance.md is rendered from benchmarks/results.json; it must not drift.
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import bench_table

    results = json.loads((ROOT / "benchmarks" / "results.json").read_text("utf-8"))
    committed = (ROOT / "docs" / "performance.md").read_text("utf-8")
    assert committed == bench_table.page(results), (
        f"docs/performance.md is stale: regenerate it with `{bench_table.REGENERATE}`"
    )


def _example3a_help() -> str:
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return action.choices["example3a"].format_help()


def test_warp_item_without_the_extra_is_skipped_with_a_note(monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import bench_engines
    import bench_table

    monkeypatch.setattr(bench_engines.warp_engine, "available", lambda: False)
    item = bench_engines.run(quick=True, rounds=1, steps=10)
    assert item["available"] is False and not item["figures"] and not item["ratios"]
    assert "pip install '.[warp]'" in item["notes"][0]
    results = json.loads((ROOT / "benchmarks" / "results.json").read_text("utf-8"))
    results["items"]["warp"] = item
    page = bench_table.page(results)
    assert f"Item warp not measured: {item['notes'][0]}" in page
    assert "| warp |" not in page and "Float32's numbers" not in page
