"""MuJoCo's own warnings become a failing check that names them, and leave no log file."""

from __future__ import annotations

import os

import mujoco
import numpy as np
import pytest

from validate import pipeline
from validate.checks import warnings as warning_checks
from validate.checks.check import CheckId, find
from validate.checks.study import VARIANTS
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim, reference_rk4

Q0 = np.array([-0.72273425, 1.4454685])  # Example 3A's start, theta2 >= 0 [rad]


def test_bad_control_warning_fails_the_check_by_name(tmp_path, model_path) -> None:
    model = mujoco_arm.load(model_path)
    ctrl = np.zeros((100, 2))
    ctrl[50] = np.nan
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        run = mujoco_sim.simulate(model, np.zeros(2), np.zeros(2), ctrl, dt=0.001, integrator="rk4")
    finally:
        os.chdir(cwd)
    check = warning_checks.mujoco_warnings(run.warnings)
    assert not check.passed and check.value == 1
    assert "mjWARN_BADCTRL" in check.detail
    assert "Nan, Inf or huge value in CTRL at ACTUATOR 0" in check.detail
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists(), "the warning text was captured, not logged"


def test_no_warnings_passes() -> None:
    check = warning_checks.mujoco_warnings(())
    assert check.passed and check.value == 0 and check.detail == "none"


def test_a_warning_text_alone_fails_the_check() -> None:
    check = warning_checks.mujoco_warnings(("Nan, Inf or huge value in QACC at DOF 0.",))
    assert not check.passed and check.value == 1 and "QACC" in check.detail


def test_one_kind_raised_by_several_runs_counts_once() -> None:
    check = warning_checks.mujoco_warnings(
        ("mjWARN_BADQACC (1x) (in the rerun at dt = 0.0005 s)", "mjWARN_BADQACC (3x)")
    )
    assert not check.passed and check.value == 1


# 2000 joint equalities whose constraint rows cannot fit a 16 kB arena: every mj_forward
# warns mjWARN_CNSTRFULL and drops them, so the arm still moves as the book's (the
# constraints never act) while MuJoCo warns at every call.
ARENA_FULL = (
    ("<actuator>", "<equality>" + '<joint joint1="joint1" joint2="joint2"/>' * 2000
     + "</equality><actuator>"),
    ("<option ", '<size memory="16K"/><option '),
)  # fmt: skip
ARENA_TEXT = "Insufficient arena memory for the number of constraints"
REFERENCE = next(v.label for v in VARIANTS if v.key == "reference_rk4")


def test_reference_rk4_catches_mj_forward_warnings(
    mutant, model_path, tmp_path, monkeypatch, capfd
) -> None:
    model = mujoco_arm.load(mutant(*ARENA_FULL))
    data = mujoco.MjData(model)
    with mujoco_model.warning_texts():
        mujoco.mj_forward(model, data)
    assert data.warning[mujoco.mjtWarning.mjWARN_CNSTRFULL].number == 1, "mj_forward warns"
    tau = np.zeros((10, 2))
    monkeypatch.chdir(tmp_path)  # where MuJoCo's own handler would write MUJOCO_LOG.TXT
    run = reference_rk4.reference_rollout(model, Q0, np.zeros(2), tau, tau, tau, dt=0.01)
    quiet = reference_rk4.reference_rollout(
        mujoco_arm.load(model_path), Q0, np.zeros(2), tau, tau, tau, dt=0.01
    )
    assert run.warnings[0] == "mjWARN_CNSTRFULL (40x)", run.warnings  # 4 stages, 10 steps
    assert any(ARENA_TEXT in w for w in run.warnings), run.warnings
    assert quiet.warnings == ()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists(), "the warning text was captured, not logged"
    assert ARENA_TEXT not in capfd.readouterr().err


@pytest.mark.slow
def test_convergence_command_reports_the_reference_rk4_warning(example3a, mutant) -> None:
    results = pipeline.convergence_study(example3a, model_path=mutant(*ARENA_FULL))
    check = find(results.checks, CheckId.WARNINGS)
    assert not check.passed and check.value == 1
    assert f"(in convergence '{REFERENCE}')" in check.detail
    reference = next(e for e in check.detail.split("; ") if e.endswith(f"'{REFERENCE}')"))
    assert reference.startswith("mjWARN_CNSTRFULL"), check.detail
    assert any(
        ARENA_TEXT in e and e.endswith(f"'{REFERENCE}')") for e in check.detail.split("; ")
    ), check.detail
