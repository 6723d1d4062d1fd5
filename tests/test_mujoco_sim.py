"""mujoco_sim's runs are bit for bit those of plain reference loops, and leave a caller's
model and control callback alone.

`site_positions` reuses a given MjData and takes its views once; `simulate` and
`simulate_batch` hand it, and the initial state, the run's own MjData; and a model that
already has the requested timestep and integrator runs without a copy. Each computes
what the straightforward loop written out here computes (a fresh MjData per run, a copy
of the model): exact equality, the same computation on two code paths.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest
from mujoco import rollout as mj_rollout

from validate.engines import mujoco_arm, mujoco_sim, reference_rk4


def _reference_sites(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """The plain site loop: a fresh MjData, mj_kinematics per state."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mujoco_arm.SITE_NAME)
    data = mujoco.MjData(model)
    out = np.empty((len(qpos), 2))
    for k, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[k] = data.site_xpos[site, :2]
    return out


def test_site_positions_in_a_used_mjdata_are_exact(model_path, assert_close) -> None:
    model = mujoco_arm.load(model_path)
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


def test_simulate_measures_sites_from_its_recorded_qpos(model_path, assert_close) -> None:
    model = mujoco_arm.load(model_path)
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
    """simulate written out plainly: a copy of the model, three fresh MjData."""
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
def test_simulate_matches_the_plain_rollout(dt, integrator, model_path, assert_close) -> None:
    model = mujoco_arm.load(model_path)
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


def test_a_callers_control_callback_is_kept_and_does_not_drive_held_runs(model_path) -> None:
    """mjcb_control is global: a held-control run must neither use nor remove a user's."""
    model = mujoco_arm.load(model_path)
    calls = []

    def users_callback(m, d) -> None:
        calls.append(d.time)
        d.ctrl[:] = 1e3

    ctrl = np.zeros((20, 2))
    zero = (np.zeros(2), np.zeros(2))
    mujoco.set_mjcb_control(users_callback)
    try:
        held = mujoco_sim.simulate(model, *zero, ctrl, dt=0.001, integrator="rk4")
        reference = reference_rk4.reference_rollout(model, *zero, ctrl, ctrl, ctrl, dt=0.001)
        assert mujoco.get_mjcb_control() is users_callback
    finally:
        mujoco.set_mjcb_control(None)
    free = mujoco_sim.simulate(model, *zero, ctrl, dt=0.001, integrator="rk4")
    free_reference = reference_rk4.reference_rollout(model, *zero, ctrl, ctrl, ctrl, dt=0.001)
    assert calls == [], "the user's callback ran inside the harness's runs"
    np.testing.assert_array_equal(held.qpos, free.qpos, err_msg="same run with and without it")
    np.testing.assert_array_equal(reference.qpos, free_reference.qpos, err_msg="reference RK4")
