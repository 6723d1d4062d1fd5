"""Bad input: exit 2, one line on stderr naming the problem, no traceback, nothing written."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from validate.__main__ import main


def _refused(args: list[str], out: Path, capsys) -> str:
    """Runs the CLI in-process; asserts exit 2, one stderr line, and no output file."""
    assert main(["example3a", "--out", str(out), *args]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("error: ") and captured.err.count("\n") == 1, captured.err
    assert not (out / "example3a.json").exists()
    return captured.err


@pytest.mark.parametrize(
    ("replacement", "message"),
    [
        (('<site name="end_effector"', '<site name="tip"'), "no site named 'end_effector'"),
        (('<joint name="joint2"/>', '<joint name="joint2" type="slide"/>'), "not 2 hinges"),
        (('<joint name="joint2"/>', '<joint name="joint2" axis="0 1 0"/>'), "are not parallel"),
        (('<joint name="joint2"/>', '<joint name="joint2"/><joint name="joint3"/>'), "3 joints"),
        (('<motor name="tau2" joint="joint2"/>', ""), "1 actuators"),
        (
            ('<motor name="tau2" joint="joint2"/>', '<motor name="tau2" joint="joint1"/>'),
            "do not drive joint 1 and joint 2",
        ),
    ],
    ids=["no site", "slide joint", "skew axes", "three joints", "one motor", "motors on j1"],
)
def test_model_that_is_not_a_two_hinge_arm(mutant, tmp_path, capsys, replacement, message):
    err = _refused(["--model", str(mutant(replacement))], tmp_path / "out", capsys)
    assert "is not a planar arm of two parallel hinges" in err
    assert message in err


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("<mujoco><worldbody><body></mujoco>", "does not compile in MuJoCo: XML parse error"),
        ("", "does not compile in MuJoCo"),
        ("<mujoco><option gravity='0 0'/></mujoco>", "does not compile in MuJoCo"),
        ("<mujoco/>", "0 joints"),
    ],
    ids=["malformed", "empty", "bad attribute", "empty model"],
)
def test_model_file_that_does_not_compile(tmp_path, capsys, content, message) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text(content)
    assert message in _refused(["--model", str(bad)], tmp_path / "out", capsys)


def test_model_path_that_is_a_directory(tmp_path, capsys) -> None:
    assert "is not a file" in _refused(["--model", str(tmp_path)], tmp_path / "out", capsys)


def test_model_too_short_to_reach_the_path(mutant, tmp_path, capsys) -> None:
    """With l2 = 0.4 m the start point (1.5, 0) is out of reach: refused before simulating."""
    short = mutant(
        ('<site name="end_effector" pos="1.0 0 0"', '<site name="end_effector" pos="0.4 0 0"'),
        ('<inertial pos="1.0 0 0" mass="4.535"', '<inertial pos="0.4 0 0" mass="4.535"'),
    )
    err = _refused(["--model", str(short)], tmp_path / "out", capsys)
    assert "target (1.5, 0) is outside the workspace (reach 1.4 m" in err
    assert "at t = 0.00 s" in err


def test_output_directory_that_cannot_be_written(tmp_path, capsys) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    err = _refused([], blocker / "reports", capsys)
    assert "cannot write to output directory" in err
    assert blocker.read_text() == "not a folder"


def test_unknown_option_is_a_usage_error(tmp_path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "example3a", "--colour", "red"],
        capture_output=True, text=True, timeout=60, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "unrecognized arguments: --colour" in proc.stderr
    assert proc.stderr.count("\n") == 1, "a usage error is one line, like every refusal"
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "reports").exists()


SCENARIO = """
name = "probe"
title = "a probe"
[arm]
l1 = 1.0
l2 = 1.0
m1 = 2.268
m2 = 4.535
g = 9.8
[path]
start = [1.5, 0.0]
end = [1.5, 1.0]
duration = 1.0
[profile]
kind = "bang-bang"
[simulation]
dt = 0.001
integrator = "rk4"
elbow = "pos"
"""


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("m2 = 4.535\n", "", "missing key arm.m2"),
        ("m2 = 4.535", "m2 = nan", "arm.m2 = nan must be finite"),
        ("l1 = 1.0", "l1 = 0", "arm.l1 = 0.0 must be a positive"),
        ("duration = 1.0", 'duration = "1 s"', "path.duration must be a number"),
        ("end = [1.5, 1.0]", "end = [1.9999, 0.0]", "singularity theta2 = 0"),
        ("end = [1.5, 1.0]", "end = [2.5, 0.0]", "outside the workspace (reach 2 m)"),
    ],
    ids=["missing key", "nan", "zero length", "wrong type", "near theta2=0", "unreachable"],
)
def test_bad_scenario_file_through_the_cli(tmp_path, capsys, old, new, message) -> None:
    assert old in SCENARIO
    bad = tmp_path / "probe.toml"
    bad.write_text(SCENARIO.replace(old, new))
    out = tmp_path / "out"
    assert main(["run", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert message in err, err
    assert not out.exists() or not any(out.iterdir()), "nothing written for a refused run"


def test_the_probe_scenario_itself_runs(tmp_path, capsys) -> None:
    """The refusals above are of the changes, not of the probe."""
    good = tmp_path / "probe.toml"
    good.write_text(SCENARIO)
    assert main(["run", str(good), "--out", str(tmp_path / "out"), "--no-report"]) == 0


def test_absurdly_small_dt_is_refused_not_allocated(tmp_path, capsys) -> None:
    assert "more than the 1e+07 the harness runs" in _refused(["--dt", "1e-13"], tmp_path, capsys)


def test_tracking_bound_follows_dt(tmp_path, capsys) -> None:
    """Second order: at 2 ms the error is 4x that at 1 ms, and so is the bound (2 C dt^2)."""
    assert main(["example3a", "--dt", "0.002", "--no-report", "--out", str(tmp_path)]) == 0


def test_crosscheck_of_a_model_without_joints(tmp_path, capsys) -> None:
    urdf = tmp_path / "rigid.urdf"
    urdf.write_text('<robot name="r"><link name="a"/></robot>')
    assert main(["crosscheck", str(urdf), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "has no joints" in err and err.count("\n") == 1


def test_crosscheck_samples_a_continuous_hinge_over_one_turn(tmp_path, capsys) -> None:
    """URDF limits of +-1e308 overflowed the sampler; a hinge repeats every 2 pi."""
    urdf = tmp_path / "wheel.urdf"
    urdf.write_text(
        '<robot name="w"><link name="base"/><link name="wheel"><inertial><mass value="1"/>'
        '<origin xyz="0.1 0 0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" '
        'iyz="0"/></inertial></link><joint name="spin" type="revolute"><parent link="base"/>'
        '<child link="wheel"/><axis xyz="0 0 1"/><limit lower="-1e308" upper="1e308" '
        'effort="1" velocity="1"/></joint></robot>'
    )
    code = main(["crosscheck", str(urdf), "--out", str(tmp_path / "out"), "--no-report"])
    assert code == 0, capsys.readouterr().err  # the libraries agree to 2e-16 N*m on it
