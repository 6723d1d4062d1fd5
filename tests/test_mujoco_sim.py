"""Speed edits made for issue 7 keep every result bit for bit.

`site_positions` reuses a given MjData and takes its views once; `simulate` and
`simulate_batch` hand it, and the initial state, the run's own MjData; and a model that
already has the requested timestep and integrator runs without a copy. Each computes
what the code before the edits computed: exact equality, the same computation on two
code paths.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest
from conftest import MODEL, assert_close
from mujoco import rollout as mj_rollout

from validate.engines import mujoco_arm, mujoco_sim


def _reference_sites(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """The site loop as it was written before the speed edit."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mujoco_arm.SITE_NAME)
    data = mujoco.MjData(model)
    out = np.empty((len(qpos), 2))
    for k, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[k] = data.site_xpos[site, :2]
    return out


def test_site_positions_in_a_used_mjdata_are_exact() -> None:
    model = mujoco_arm.load(MODEL)
    qpos = np.random.default_rng(7).uniform(-np.pi, np.pi, (64, 2))
    used = mujoco.MjData(model)
    used.qvel[:] = 3.0
    used.ctrl[:] = 10.0
    mujoco.mj_step(model, used)  # leaves derived fields of another state behind
    assert_close(
        mujoco_sim.site_positions(model, qpos, data=used),
        _reference_sites(model, qpos),
        atol=0,
        rtol=0,
        msg="site positions computed in a reused MjData",
    )
    assert_close(
        mujoco_sim.site_positions(model, qpos),
        _reference_sites(model, qpos),
        atol=0,
        rtol=0,
        msg="site positions computed in a fresh MjData",
    )


def test_simulate_measures_sites_from_its_recorded_qpos() -> None:
    model = mujoco_arm.load(MODEL)
    ctrl = np.random.default_rng(8).uniform(-50.0, 50.0, (40, 2))
    run = mujoco_sim.simulate(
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


def _reference_run(model: mujoco.MjModel, qpos0, qvel0, ctrl, *, dt: float, integrator: str):
    """simulate as written before the speed edits: a copy, three fresh MjData."""
    run_model = copy.copy(model)
    run_model.opt.timestep = dt
    run_model.opt.integrator = mujoco_sim.INTEGRATORS[integrator]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    start = mujoco.MjData(run_model)
    start.qpos[:] = qpos0
    start.qvel[:] = qvel0
    initial = np.empty(mujoco.mj_stateSize(run_model, spec))
    mujoco.mj_getState(run_model, start, initial, spec)
    state, _ = mj_rollout.rollout(run_model, mujoco.MjData(run_model), initial[None], ctrl[None])
    qpos = np.concatenate([initial[None], state[0]])[:, 1 : 1 + run_model.nq]
    return qpos, _reference_sites(run_model, qpos)


@pytest.mark.parametrize(
    ("dt", "integrator"),
    [(0.001, "rk4"), (0.002, "rk4"), (0.001, "euler")],
    ids=["model's own dt and integrator (no copy)", "other dt", "other integrator"],
)
def test_simulate_matches_the_code_before_the_speed_edits(dt: float, integrator: str) -> None:
    model = mujoco_arm.load(MODEL)
    timestep, integrator_before = model.opt.timestep, model.opt.integrator
    qpos0, qvel0 = np.array([-0.7, 1.4]), np.array([0.3, -0.2])
    ctrl = np.random.default_rng(9).uniform(-50.0, 50.0, (30, 2))
    qpos, site = _reference_run(model, qpos0, qvel0, ctrl, dt=dt, integrator=integrator)
    run = mujoco_sim.simulate(model, qpos0, qvel0, ctrl, dt=dt, integrator=integrator)
    assert_close(run.qpos, qpos, atol=0, rtol=0, msg=f"qpos, {integrator} at dt = {dt}")
    assert_close(run.site, site, atol=0, rtol=0, msg=f"site, {integrator} at dt = {dt}")
    batch = mujoco_sim.simulate_batch(
        model, qpos0, qvel0, np.stack([ctrl, ctrl]), dt=dt, integrators=[integrator, "rk4"]
    )
    assert_close(batch[0].site, site, atol=0, rtol=0, msg="simulate_batch's sites")
    # The caller's model is never modified, copied or not.
    assert (model.opt.timestep, model.opt.integrator) == (timestep, integrator_before)
