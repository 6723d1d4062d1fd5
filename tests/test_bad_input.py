"""Bad input to the commands that run a scenario (example3a, run): exit 2, one line on
stderr naming the problem, no traceback, nothing written."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from validate.__main__ import main
from validate.task import scenario


def _refused(args: list[str], out: Path, capsys) -> str:
    """Runs the CLI in-process; asserts exit 2, one stderr line, and no output file."""
    assert main(["example3a", "--out", str(out), *args]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("error: ") and captured.err.count("\n") == 1, captured.err
    assert not (out / "example3a.json").exists()
    return captured.err


# Options.


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--model", "no/such/file.xml"], "does not exist"),
        (["--dt", "0.0003"], "does not divide"),
        (["--dt", "-1"], "must be a positive"),
        (["--elbow", "up"], "invalid choice"),
    ],
)
def test_bad_option_exits_2_with_one_line(tmp_path, args, message) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "example3a", "--out", str(tmp_path / "o"), *args],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "o" / "example3a.json").exists()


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


@pytest.mark.parametrize(
    ("argv", "help_of"),
    [
        (["example3a", "--colour", "red"], "python -m validate example3a"),
        (["run", "horizontal", "--colour"], "python -m validate run"),
        (["crosscheck", "arm.xml", "--colour"], "python -m validate crosscheck"),
        (["convergence", "extra"], "python -m validate convergence"),
        (["list", "--colour"], "python -m validate list"),
        # Before the command the option is the top level's, and so is the help.
        (["--colour", "example3a"], "python -m validate"),
    ],
)
def test_unrecognized_arguments_point_to_the_help_that_lists_the_options(
    argv, help_of, capsys
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    unknown = " ".join(a for a in argv if a in ("--colour", "red", "extra"))
    assert capsys.readouterr().err == (
        f"error: unrecognized arguments: {unknown}; see `{help_of} --help`\n"
    )
    with pytest.raises(SystemExit) as exc:  # the help named is there
        main([*help_of.split()[3:], "--help"])
    assert exc.value.code == 0
    assert help_of in capsys.readouterr().out


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-0.001"])
def test_cli_rejects_non_positive_or_non_finite_dt(value, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["example3a", "--dt", value])
    assert exc.value.code == 2
    assert "must be a positive finite number" in capsys.readouterr().err


def test_absurdly_small_dt_is_refused_not_allocated(tmp_path, capsys) -> None:
    assert "more than the 4e+06 the harness runs" in _refused(["--dt", "1e-13"], tmp_path, capsys)


# Models.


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


def test_malformed_xml_exits_2(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    assert main(["example3a", "--model", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: model file") and err.count("\n") == 1
    assert not (tmp_path / "o" / "example3a.json").exists()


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


# Outputs.


def test_output_directory_that_cannot_be_written(tmp_path, capsys) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    err = _refused([], blocker / "reports", capsys)
    assert "cannot write to output directory" in err
    assert blocker.read_text() == "not a folder"


@pytest.mark.parametrize("command", [["example3a"], ["run", "horizontal"], ["crosscheck"]])
@pytest.mark.parametrize("below", [False, True], ids=["the-file", "below-the-file"])
def test_out_that_is_a_file_says_so(tmp_path, capsys, model_path, command, below) -> None:
    blocker = tmp_path / "results"
    blocker.write_text("not a folder")
    out = blocker / "sub" if below else blocker
    args = [*command, str(model_path)] if command == ["crosscheck"] else command
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    which = str(blocker) if below else "it"
    assert err == (
        f"error: cannot write to output directory {out}: {which} is a file, not a folder; "
        "choose another folder with --out (or --json), or move the file away\n"
    )
    assert "File exists" not in err and "Not a directory" not in err
    assert blocker.read_text() == "not a folder"
    assert [p.name for p in tmp_path.iterdir()] == ["results"]  # nothing else written


def test_output_never_clobbers_a_foreign_file(tmp_path, capsys, model_path) -> None:
    precious = tmp_path / "notes.json"
    precious.write_text("my notes")
    assert main(["example3a", "--json", str(precious)]) == 2
    assert precious.read_text() == "my notes"
    assert main(["example3a", "--model", str(model_path), "--json", str(model_path)]) == 2
    assert "input file" in capsys.readouterr().err


# Scenario files.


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


@pytest.mark.parametrize(
    ("replace", "message"),
    [
        (("end = [-0.6, 1.45]", "end = [-1.6, 1.45]"), "is outside the workspace"),
        (("accel_time = 0.4", "accel_time = 0.8"), "shorter than half the duration"),
        (("dt = 0.00025", "dt = 0.0003"), "does not divide"),
    ],
    ids=["reach", "ramp", "dt"],
)
def test_bad_task_exits_2_before_writing_anything(tmp_path, replace, message) -> None:
    source = scenario.resources.files("validate.task") / "scenarios" / "horizontal.toml"
    bad = tmp_path / "bad.toml"
    text = source.read_text("utf-8")
    assert replace[0] in text
    bad.write_text(text.replace(*replace))
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "run", str(bad), "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr and proc.stderr.count("\n") == 1
    assert "Traceback" not in proc.stderr
    assert not out.exists() or not any(out.iterdir())


def test_unknown_scenario_name_lists_the_shipped_ones(capsys) -> None:
    assert main(["run", "nope"]) == 2
    assert "known scenarios: example3a, horizontal" in capsys.readouterr().err
