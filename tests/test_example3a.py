"""Example 3A end to end: each check at its tolerance, the JSON, and the CLI's verdict."""

from __future__ import annotations

import json

import pytest

from validate.__main__ import main
from validate.arm import closed_form
from validate.checks import tolerances, torques
from validate.checks.check import CheckId, find
from validate.engines import mujoco_arm
from validate.results import TableRow
from validate.task import plan


@pytest.mark.parametrize(
    ("name", "tolerance"),
    [
        (CheckId.ARM_PARAMETERS, tolerances.ARM_PARAMETERS),
        (CheckId.ASSUMPTIONS, tolerances.ASSUMPTIONS),
        (CheckId.WARNINGS, tolerances.WARNINGS),
    ],
)
def test_check_passes_at_its_tolerance(example3a_results, name, tolerance) -> None:
    c = find(example3a_results.checks, name)
    assert (c.tolerance, c.unit, c.reason) == (tolerance.value, tolerance.unit, tolerance.reason)
    assert c.value <= tolerance.value, f"{name}: {c.value} {c.unit} > {tolerance.value}; {c.detail}"
    assert c.passed


@pytest.mark.parametrize("name", [CheckId.TORQUE_RNEA, CheckId.TORQUE_MJ_INVERSE])
def test_torques_pass_at_the_bound_of_their_scale(example3a_results, example3a, model_path, name):
    """The torque bound is atol + round-off of the largest torque part on the plan's states
    (the model's arm, as the pipeline computes them)."""
    arm = mujoco_arm.facts(mujoco_arm.load(model_path)).arm
    s = plan.build(example3a.path, arm, elbow=example3a.elbow, dt=example3a.dt).states
    scale = torques.parts_scale(closed_form.torques(s.theta, s.omega, s.alpha, arm))
    tol = tolerances.torque_tolerance(scale)
    c = find(example3a_results.checks, name)
    assert (c.tolerance, c.unit, c.reason) == (tol.value, tol.unit, tol.reason)
    assert 125 < scale < 130, "tau1 peaks at 125 N*m; its accelerating part a little higher"
    assert c.passed, f"{name}: {c.value} {c.unit} > {tol.value}; {c.detail}"


def test_tracking_passes_at_what_the_harness_accepts(example3a_results, example3a):
    """1e-6 m per metre of path, fixed before the run: 1e-6 m on Example 3A's 1 m path."""
    c = find(example3a_results.checks, CheckId.TRACKING)
    assert example3a.tracking_tolerance is None
    assert (c.tolerance, c.unit) == (1e-6 * example3a.length, "m") == (1e-6, "m")
    assert "1e-06 m per metre of path" in c.reason, c.reason
    assert c.value <= c.tolerance, f"{c.value} m > {c.tolerance} m; {c.detail}"
    assert c.passed


def test_tracking_numbers_are_those_of_the_design(example3a_results) -> None:
    """Second order with midpoint controls: 4.6e-7 m at 1 ms, mostly along the path."""
    t = example3a_results.tracking
    assert 4.5e-7 < t.max_error_m < 4.7e-7
    assert t.rms_error_m < t.max_error_m
    assert t.max_cross_track_m <= t.max_error_m
    assert t.final_error_m <= t.max_error_m


def test_torque_gaps_are_round_off_not_zero(example3a_results) -> None:
    """A gap of exactly 0 would mean the same code ran twice, not two libraries."""
    for name in (CheckId.TORQUE_RNEA, CheckId.TORQUE_MJ_INVERSE):
        assert 0 < find(example3a_results.checks, name).value < 1e-10


def test_json_schema(example3a_results) -> None:
    doc = json.loads(example3a_results.to_json())
    assert doc["passed"] is True
    assert {"passed", "checks", "table", "tracking", "environment"} <= doc.keys()
    for c in doc["checks"]:
        assert {"name", "passed", "value", "tolerance", "unit", "detail"} <= c.keys()
    assert len(doc["table"]) == 12
    for row in doc["table"]:
        assert set(TableRow.__dataclass_fields__) == row.keys()
    assert [r["side"] for r in doc["table"] if r["t"] == 0.5] == ["left", "right"]
    assert set(doc["tracking"]) >= {"max_error_m", "rms_error_m", "final_error_m",
                                    "max_cross_track_m"}  # fmt: skip
    env = doc["environment"]
    assert {"python", "numpy", "mujoco", "pinocchio", "model_sha256"} <= env.keys()
    assert len(env["model_sha256"]) == 64


def test_cli_passes_and_writes_json(example3a_cli) -> None:
    """`python -m validate example3a --out DIR`: the checks, the table, the verdict."""
    assert example3a_cli.code == 0, example3a_cli.err
    printed = example3a_cli.out
    for name in (CheckId.ARM_PARAMETERS, CheckId.TORQUE_RNEA, CheckId.TRACKING):
        assert name in printed
    assert "1e-09" in printed and "N*m" in printed  # value, tolerance, unit are shown
    assert "(left)" in printed and "(right)" in printed
    doc = example3a_cli.doc()
    assert doc["passed"] is True
    assert f"PASS: all {len(doc['checks'])} checks passed" in printed


def test_python_dash_m_entry_point(example3a_cli) -> None:
    """The same run, as a process: `python -m validate` exits 0 and writes its results."""
    assert example3a_cli.code == 0, example3a_cli.err
    assert (example3a_cli.folder / "example3a.json").is_file()


def test_euler_fails_tracking(tmp_path, capsys) -> None:
    """First order: 1.1e-3 m at 1 ms, a thousand times the bound."""
    assert main(["example3a", "--integrator", "euler", "--no-report", "--out", str(tmp_path)]) == 1
    assert CheckId.TRACKING in capsys.readouterr().out.split("FAIL: ")[-1]


def test_tracking_bound_does_not_follow_dt(tmp_path, capsys) -> None:
    """At 2 ms the error is 4x that at 1 ms (1.8e-6 m), the bound is still 1e-6 m: FAIL,
    with a dt that would pass named from the observed order."""
    assert main(["example3a", "--dt", "0.002", "--no-report", "--out", str(tmp_path)]) == 1
    doc = json.loads((tmp_path / "example3a.json").read_text("utf-8"))
    c = next(c for c in doc["checks"] if c["name"] == CheckId.TRACKING)
    assert not c["passed"] and c["tolerance"] == 1e-6
    assert "dt <= 0.00148 s meets 1e-06 m: use --dt 0.001" in c["detail"], c["detail"]


def test_a_coarse_dt_fails_tracking_and_names_a_dt_that_passes(tmp_path, capsys) -> None:
    """0.1 s: 4.7 mm of error, which the old 2 C dt^2 bound passed; the order says 1 ms."""
    assert main(["example3a", "--dt", "0.1", "--no-report", "--out", str(tmp_path)]) == 1
    doc = json.loads((tmp_path / "example3a.json").read_text("utf-8"))
    by_name = {c["name"]: c for c in doc["checks"]}
    tracking = by_name[CheckId.TRACKING]
    assert not tracking["passed"] and 4e-3 < tracking["value"] < 5e-3
    assert "use --dt 0.001" in tracking["detail"], tracking["detail"]
    # The error is the integrator's: it converges at second order and vanishes.
    assert by_name[CheckId.TRACKING_ORDER]["passed"]
    assert by_name[CheckId.TRACKING_VANISHES]["passed"]
