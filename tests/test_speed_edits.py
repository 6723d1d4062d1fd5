"""Speed edits made for issue 7 keep every result bit for bit.

`site_positions` now reuses a given MjData and takes its views once, and `simulate`
hands it the run's own MjData. Both compute what the plain loop over a fresh MjData
computes: exact equality, since it is the same computation on two code paths.
"""

from __future__ import annotations

import mujoco
import numpy as np
from conftest import MODEL, assert_close

from validate.engines import mujoco_engine


def _reference_sites(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """The site loop as it was written before the speed edit."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mujoco_engine.SITE_NAME)
    data = mujoco.MjData(model)
    out = np.empty((len(qpos), 2))
    for k, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[k] = data.site_xpos[site, :2]
    return out


def test_site_positions_in_a_used_mjdata_are_exact() -> None:
    model = mujoco_engine.load(MODEL)
    qpos = np.random.default_rng(7).uniform(-np.pi, np.pi, (64, 2))
    used = mujoco.MjData(model)
    used.qvel[:] = 3.0
    used.ctrl[:] = 10.0
    mujoco.mj_step(model, used)  # leaves derived fields of another state behind
    assert_close(
        mujoco_engine.site_positions(model, qpos, data=used),
        _reference_sites(model, qpos),
        atol=0,
        rtol=0,
        msg="site positions computed in a reused MjData",
    )
    assert_close(
        mujoco_engine.site_positions(model, qpos),
        _reference_sites(model, qpos),
        atol=0,
        rtol=0,
        msg="site positions computed in a fresh MjData",
    )


def test_simulate_measures_sites_from_its_recorded_qpos() -> None:
    model = mujoco_engine.load(MODEL)
    ctrl = np.random.default_rng(8).uniform(-50.0, 50.0, (40, 2))
    run = mujoco_engine.simulate(
        model, np.array([-0.7, 1.4]), np.zeros(2), ctrl, dt=0.001, integrator="rk4"
    )
    assert_close(
        run.site,
        _reference_sites(model, run.qpos),
        atol=0,
        rtol=0,
        msg="simulate's sites against the plain loop over its qpos",
    )
    # The check can fail: the sites of the initial state differ from those after the run.
    assert not np.array_equal(run.site[-1], run.site[0])
    assert run.warnings == ()
