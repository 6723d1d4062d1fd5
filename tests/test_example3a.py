"""Example 3A end to end: one test per check at its tolerance, the JSON, the CLI, and
wrong models that must make the harness FAIL."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import MODEL

from validate.__main__ import main
from validate.checks import tolerances
from validate.checks import tracking as tracking_checks
from validate.checks.check import Check
from validate.results import TableRow
from validate.task import scenario


def check(results, name: str) -> Check:
    by_name = {c.name: c for c in results.checks}
    assert name in by_name, f"no check {name!r}; have {sorted(by_name)}"
    return by_name[name]


@pytest.mark.parametrize(
    ("name", "tolerance"),
    [
        ("model audit: arm parameters", tolerances.ARM_PARAMETERS),
        ("model audit: book assumptions", tolerances.ASSUMPTIONS),
        ("torque: analytic vs RNEA", tolerances.TORQUE_CROSSCHECK),
        ("torque: analytic vs mj_inverse", tolerances.TORQUE_CROSSCHECK),
        # 2 C dt^2 with the C that example3a.toml declares (0.46 m/s^2): 9.2e-7 m at 1 ms.
        (
            "tracking: max end-effector error",
            tracking_checks.tracking_tolerance(scenario.load_named("example3a")),
        ),
        ("MuJoCo warnings", tolerances.WARNINGS),
    ],
)
def test_check_passes_at_its_tolerance(example3a_results, name, tolerance) -> None:
    c = check(example3a_results, name)
    assert (c.tolerance, c.unit, c.reason) == (tolerance.value, tolerance.unit, tolerance.reason)
    assert c.value <= tolerance.value, f"{name}: {c.value} {c.unit} > {tolerance.value}; {c.detail}"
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
    for name in ("torque: analytic vs RNEA", "torque: analytic vs mj_inverse"):
        assert 0 < check(example3a_results, name).value < 1e-10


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


def test_cli_passes_and_writes_json(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["example3a", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    for name in ("model audit: arm parameters", "torque: analytic vs RNEA", "tracking"):
        assert name in printed
    assert "1e-09" in printed and "N*m" in printed  # value, tolerance, unit are shown
    assert "(left)" in printed and "(right)" in printed
    doc = json.loads((out / "example3a.json").read_text())
    assert doc["passed"] is True
    assert f"PASS: all {len(doc['checks'])} checks passed" in printed


def test_python_dash_m_entry_point(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "example3a", "--json", str(tmp_path / "r.json")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "r.json").is_file()


# A wrong model must FAIL, naming the check that catches it.
@pytest.mark.parametrize(
    ("replacement", "failing"),
    [
        (('mass="4.535"', 'mass="4.58035"'), "model audit: arm parameters"),  # m2 + 1 %
        (('gravity="0 -9.8 0"', 'gravity="0 -9.81 0"'), "model audit: arm parameters"),
        (('damping="0"', 'damping="0.1"'), "torque: analytic vs mj_inverse"),
        (('<motor gear="1"', '<motor gear="2"'), "tracking: max end-effector error"),
    ],
    ids=["m2+1%", "g=9.81", "damping", "gear2"],
)
def test_wrong_model_fails_with_the_check_named(mutant, tmp_path, capsys, replacement, failing):
    model = mutant(replacement)
    code = main(["example3a", "--model", str(model), "--out", str(tmp_path / "out"), "--no-report"])
    printed = capsys.readouterr().out
    assert code == 1
    assert "FAIL: " in printed and failing in printed.split("FAIL: ")[-1]
    doc = json.loads((tmp_path / "out" / "example3a.json").read_text())
    assert doc["passed"] is False
    assert not next(c for c in doc["checks"] if c["name"] == failing)["passed"]


def test_euler_fails_tracking(tmp_path, capsys) -> None:
    """First order: 1.1e-3 m at 1 ms, a thousand times the bound."""
    assert main(["example3a", "--integrator", "euler", "--no-report", "--out", str(tmp_path)]) == 1
    assert "tracking: max end-effector error" in capsys.readouterr().out.split("FAIL: ")[-1]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--model", "no/such/file.xml"], "does not exist"),
        (["--dt", "0.0003"], "does not divide"),
        (["--dt", "-1"], "must be a positive"),
        (["--elbow", "up"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, message) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "example3a", "--out", str(tmp_path / "o"), *args],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "o" / "example3a.json").exists()


def test_malformed_xml_exits_2(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    assert main(["example3a", "--model", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: model file") and err.count("\n") == 1
    assert not (tmp_path / "o" / "example3a.json").exists()


def test_output_never_clobbers_a_foreign_file(tmp_path, capsys) -> None:
    precious = tmp_path / "notes.json"
    precious.write_text("my notes")
    assert main(["example3a", "--json", str(precious)]) == 2
    assert precious.read_text() == "my notes"
    assert main(["example3a", "--model", str(MODEL), "--json", str(MODEL)]) == 2
    assert "input file" in capsys.readouterr().err
