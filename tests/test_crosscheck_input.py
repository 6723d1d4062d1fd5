"""Every numeric option of `crosscheck` is finite and within its stated range, else
exit 2 with one line and nothing written; just inside the range is taken."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from validate import crosscheck
from validate.__main__ import CROSSCHECK_EFFECTS, main
from validate.crosscheck import erd
from validate.errors import ValidateError

PENDULUM = erd.find("double_pendulum_simple")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--qd-max", "1e200"], "--qd-max must be finite, from 0 to 1000 rad/s"),
        (["--qd-max", "1000.001"], "--qd-max must be finite"),
        (["--qdd-max", "1.000001e6"], "--qdd-max must be finite, from 0 to 1e+06 rad/s^2"),
        (["--qd-max", "nan"], "must be a non-negative finite number"),
        (["--atol", "inf"], "must be a non-negative finite number"),
        (["--rtol", "1"], "--rtol must be a finite number in [0, 1)"),
        (["--rtol=-1e-9"], "must be a non-negative finite number"),
        (["--states", "1000001"], "states must be from 1 to 1000000"),
    ],
    ids=["qd-1e200", "qd-just-over", "qdd-just-over", "qd-nan", "atol-inf", "rtol-1",
         "rtol-negative", "states-over"],
)  # fmt: skip
def test_out_of_range_exits_2_with_one_line(tmp_path, args, message) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "crosscheck", str(PENDULUM), *args,
         "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert message in proc.stderr and proc.stderr.count("\n") == 1
    assert "Traceback" not in proc.stderr and "Warning" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_just_inside_the_ranges_runs(tmp_path, capsys) -> None:
    args = ["crosscheck", str(PENDULUM), "--states", "2", "--qd-max", "1000", "--qdd-max",
            "1e6", "--rtol", "0.999", "--no-report", "--out", str(tmp_path)]  # fmt: skip
    assert main(args) in (0, 1)
    out = capsys.readouterr().out
    assert "|qd| <= 1000 rad/s, |qdd| <= 1e+06 rad/s^2" in out and "nan" not in out


@pytest.mark.parametrize(
    "options",
    [
        {"n": 0}, {"n": crosscheck.STATES_MAX + 1}, {"qd_max": math.inf},
        {"qdd_max": -1.0}, {"atol": math.nan}, {"rtol": math.nan}, {"rtol": 1.0},
    ],
)  # fmt: skip
def test_the_api_refuses_the_same(options) -> None:
    with pytest.raises(ValidateError):
        crosscheck.run(PENDULUM, **options)


def test_the_parsers_effects_are_the_attributions() -> None:
    assert CROSSCHECK_EFFECTS == crosscheck.EFFECTS


def test_the_packages_former_bound_names_are_the_tolerances() -> None:
    # validate.crosscheck exported ATOL, RTOL and RTOL_WRITTEN before the bounds moved to
    # checks/tolerances: a user's test suite importing them keeps the same values.
    from validate import crosscheck
    from validate.checks import tolerances

    assert (crosscheck.ATOL, crosscheck.RTOL, crosscheck.RTOL_WRITTEN) == (
        tolerances.CROSSCHECK_ATOL, tolerances.CROSSCHECK_RTOL,
        tolerances.CROSSCHECK_RTOL_WRITTEN,
    )  # fmt: skip
