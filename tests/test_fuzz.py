"""Fuzzing with hypothesis: every input either works or is refused with ValidateError
(the CLI: exit 2 with one line); never any other exception."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from validate.__main__ import main
from validate.arm import kinematics
from validate.arm.params import Arm
from validate.errors import ValidateError
from validate.task import scenario

GOOD = (scenario.resources.files("validate.task") / "scenarios" / "example3a.toml").read_text()
KEYS = [
    line.split("=")[0].strip()
    for line in GOOD.splitlines()
    if "=" in line and not line.lstrip().startswith("#")
]
FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])

toml_values = st.one_of(
    st.floats(allow_nan=False).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "-0.0", "0", "1e308", "true", '""', "[]", "{}"]),
    st.integers(-(2**70), 2**70).map(str),
    st.text(max_size=8).map(lambda s: '"' + s.replace("\\", "").replace('"', "") + '"'),
    st.lists(st.floats(allow_nan=True), max_size=3).map(
        lambda xs: "[" + ", ".join("nan" if math.isnan(x) else repr(x) for x in xs) + "]"
    ),
)


def _parse_or_refuse(text: str) -> None:
    try:
        s = scenario.parse(text, source="fuzz")
    except ValidateError as exc:
        assert str(exc).startswith("fuzz") and "\n" not in str(exc).strip()
        return
    assert all(math.isfinite(x) and x > 0 for x in (s.arm.l1, s.arm.l2, s.duration, s.dt))
    assert scenario.NAME_PATTERN.fullmatch(s.name)


@FUZZ
@given(key=st.sampled_from(KEYS), value=toml_values)
def test_scenario_loader_with_one_value_changed(key: str, value: str) -> None:
    lines = [
        f"{key} = {value}" if "=" in line and line.split("=")[0].strip() == key else line
        for line in GOOD.splitlines()
    ]
    _parse_or_refuse("\n".join(lines))


@FUZZ
@given(text=st.text(max_size=300))
def test_scenario_loader_with_any_text(text: str) -> None:
    _parse_or_refuse(text)


@FUZZ
@given(cut=st.integers(0, len(GOOD)), junk=st.text(max_size=20))
def test_scenario_loader_with_truncated_or_spliced_text(cut: int, junk: str) -> None:
    _parse_or_refuse(GOOD[:cut] + junk)


@FUZZ
@given(name=st.text(min_size=1, max_size=80))
def test_scenario_name_cannot_leave_the_output_directory(name: str) -> None:
    text = GOOD.replace('name = "example3a"', f"name = {_toml_string(name)}")
    try:
        s = scenario.parse(text, source="fuzz")
    except ValidateError:
        return
    out = Path("/tmp/out")
    assert (out / f"{s.name}.json").resolve().parent == out.resolve()


def _toml_string(s: str) -> str:
    escaped = "".join(c if c.isprintable() and c not in '"\\' else f"\\u{ord(c):04x}" for c in s)
    return '"' + escaped + '"'


coordinates = st.floats(allow_nan=True, allow_infinity=True, width=64)


@FUZZ
@given(
    points=st.lists(st.tuples(coordinates, coordinates), min_size=1, max_size=5),
    elbow=st.sampled_from(["pos", "neg"]),
    lengths=st.tuples(st.floats(0.1, 3.0), st.floats(0.1, 3.0)),
)
def test_ik_solves_or_refuses(points, elbow, lengths) -> None:
    arm = Arm(l1=lengths[0], l2=lengths[1], m1=1.0, m2=1.0, g=9.8)
    try:
        theta = kinematics.inverse(np.array(points), arm, elbow=elbow)
    except ValidateError as exc:
        assert "workspace" in str(exc) or "singularity" in str(exc)
        return
    _, tip = kinematics.forward(theta, arm)
    np.testing.assert_allclose(tip, points, atol=1e-9, rtol=0, err_msg="IK then FK")


options = st.lists(
    st.sampled_from(
        ["--dt", "--elbow", "--integrator", "--model", "--json", "--out", "0.001", "0.0005",
         "-1", "nan", "inf", "pos", "neg", "rk4", "euler", "x", "", "/dev/null", "--help=no"]
    ),
    max_size=4,
)  # fmt: skip


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(args=options)
def test_cli_runs_or_refuses(args, tmp_path_factory, capsys) -> None:
    out = tmp_path_factory.mktemp("cli")
    argv = ["example3a", "--no-report", "--out", str(out), *args]
    cwd = os.getcwd()
    os.chdir(out)  # relative paths among the arguments (--json nan) land in the sandbox
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    finally:
        os.chdir(cwd)
    captured = capsys.readouterr()
    # Each documented exit status, with what it promises: 0 and 1 print the verdict, 2 one
    # line of error.
    assert code in (0, 1, 2), argv
    if code == 2:
        assert "Traceback" not in captured.err
        assert captured.err.strip(), f"exit 2 without a message for {argv}"
        assert captured.err.startswith("error: ") and captured.err.count("\n") == 1, argv
    else:
        verdict = "PASS: " if code == 0 else "FAIL: "
        assert any(line.startswith(verdict) for line in captured.out.splitlines()), argv
    assert not any(p.suffix == ".tmp" for p in out.rglob("*")), "temporary file left behind"
