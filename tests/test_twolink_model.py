"""Smoke test of models/twolink.xml in MuJoCo alone: it compiles, steps, and warns of nothing."""

from __future__ import annotations

import mujoco
import numpy as np

from validate.engines import mujoco_model


def test_model_steps_without_warnings(model_path) -> None:
    model = mujoco.MjModel.from_xml_path(str(model_path))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        data.ctrl[:] = rng.uniform(-50, 50, model.nu)
        mujoco.mj_step(model, data)
    assert mujoco_model.warnings(data) == (), "MuJoCo warned while stepping the arm"
    assert np.all(np.isfinite(data.qpos))


def test_model_is_the_arm_the_readme_describes(model_path, book_arm) -> None:
    model = mujoco.MjModel.from_xml_path(str(model_path))
    assert (model.nq, model.nv, model.nu, model.opt.timestep) == (2, 2, 2, 0.001)
    assert list(model.opt.gravity) == [0.0, -book_arm.g, 0.0]
    assert list(model.body_mass) == [0.0, book_arm.m1, book_arm.m2]
