"""Example 3A end to end: each check at its tolerance, the JSON, and the CLI's verdict."""

from __future__ import annotations

import json

import pytest

from validate.__main__ import main
from validate.checks import tolerances
from validate.checks.check import CheckId, find
from validate.results import TableRow


@pytest.mark.parametrize(
    ("name", "tolerance"),
    [
        (CheckId.ARM_PARAMETERS, tolerances.ARM_PARAMETERS),
        (CheckId.ASSUMPTIONS, tolerances.ASSUMPTIONS),
        (CheckId.TORQUE_RNEA, tolerances.TORQUE_CROSSCHECK),
        (CheckId.TORQUE_MJ_INVERSE, tolerances.TORQUE_CROSSCHECK),
        (CheckId.WARNINGS, tolerances.WARNINGS),
    ],
)
def test_check_passes_at_its_tolerance(example3a_results, name, tolerance) -> None:
    c = find(example3a_results.checks, name)
    assert (c.tolerance, c.unit, c.reason) == (tolerance.value, tolerance.unit, tolerance.reason)
    assert c.value <= tolerance.value, f"{name}: {c.value} {c.unit} > {tolerance.value}; {c.detail}"
    assert c.passed


def test_tracking_passes_at_twice_the_declared_constant(example3a_results, example3a, assert_close):
    """2 C dt^2 with the C that example3a.toml declares (0.46 m/s^2): 9.2e-7 m at 1 ms."""
    c = find(example3a_results.checks, CheckId.TRACKING)
    constant, dt = example3a.tracking_error_constant, example3a.dt
    assert constant is not None
    assert_close(c.tolerance, 2 * constant * dt**2, atol=0, rtol=1e-15, msg="2 C dt^2")
    assert c.unit == "m"
    assert f"C = {constant:g} m/s^2 measured on scenario 'example3a'" in c.reason, c.reason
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


def test_tracking_bound_follows_dt(tmp_path, capsys) -> None:
    """Second order: at 2 ms the error is 4x that at 1 ms, and so is the bound (2 C dt^2)."""
    assert main(["example3a", "--dt", "0.002", "--no-report", "--out", str(tmp_path)]) == 0
