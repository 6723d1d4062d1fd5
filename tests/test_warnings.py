"""MuJoCo's own warnings become a failing check that names them, and leave no log file."""

from __future__ import annotations

import os

import numpy as np

from validate.checks import warnings as warning_checks
from validate.engines import mujoco_arm, mujoco_sim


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
