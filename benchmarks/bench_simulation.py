"""Item 1: the harness's Example 3A simulation stage against `mujoco.rollout` alone.

Three ways to run the same open-loop simulation (RK4, each step's torque taken at
its midpoint and held, the end-effector site measured from the recorded qpos):

* harness: `plan.midpoint_controls` (path -> IK -> (2.13), (2.14) -> (3.14),
  (3.21) at every midpoint) then `mujoco_sim.simulate` (a copy of the model,
  a new MjData, one `mujoco.rollout` call, the site recomputed per step);
* rollout alone: the one `mujoco.rollout` call over the same precomputed controls,
  with model copy, MjData and initial state made once, outside the timing;
* naive loop: what one writes first, `mj_step` in a Python loop with the torque
  computed by the same functions for one midpoint at a time.

The harness's parts (controls, site recomputation) are timed in the same rounds to
show where its overhead over rollout goes.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
from bench_common import Record, consistency, figure, interleaved, ratio, target
from mujoco import rollout as mj_rollout

from validate.arm import closed_form
from validate.engines import mujoco_arm, mujoco_sim
from validate.task import plan, scenario, trajectory

TARGET_RATIO = 1.3
# The naive loop evaluates the same equations one midpoint at a time. numpy may take
# a SIMD path for 1000 elements and a scalar one for a single element, which can move
# a torque by an ulp (~1e-14 N*m); RK4 carries that into the site at well under 1e-12 m.
NAIVE_SITE_ATOL = 1e-12


def run(*, quick: bool, rounds: int) -> Record:
    """Times the three ways (and the harness's parts) side by side; checks they agree."""
    sc = scenario.load_named("example3a")
    dt = 0.01 if quick else sc.dt
    model = mujoco_arm.load(scenario.default_model_path())
    arm = mujoco_arm.facts(model).arm
    path = sc.path
    start = trajectory.sample(path, arm, elbow=sc.elbow, t=[0.0])
    qpos0, qvel0 = start.theta[0], start.omega[0]

    def harness() -> mujoco_sim.Rollout:
        controls = plan.midpoint_controls(path, arm, elbow=sc.elbow, dt=dt)
        return mujoco_sim.simulate(
            model, qpos0, qvel0, controls.ctrl, dt=dt, integrator=sc.integrator
        )

    controls = plan.midpoint_controls(path, arm, elbow=sc.elbow, dt=dt)
    n = len(controls.ctrl)
    run_model = copy.copy(model)
    run_model.opt.timestep = dt
    run_model.opt.integrator = mujoco_sim.INTEGRATORS[sc.integrator]
    data = mujoco.MjData(run_model)
    data.qpos[:] = qpos0
    data.qvel[:] = qvel0
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    initial = np.empty(mujoco.mj_stateSize(run_model, spec))
    mujoco.mj_getState(run_model, data, initial, spec)
    initial_batch, ctrl_batch = initial[None], controls.ctrl[None]

    def rollout_alone() -> np.ndarray:
        state, _ = mj_rollout.rollout(run_model, data, initial_batch, ctrl_batch)
        return state

    site_id = mujoco.mj_name2id(run_model, mujoco.mjtObj.mjOBJ_SITE, mujoco_arm.SITE_NAME)

    def naive_loop() -> np.ndarray:
        d = mujoco.MjData(run_model)
        d.qpos[:] = qpos0
        d.qvel[:] = qvel0
        site = np.empty((n + 1, 2))
        mujoco.mj_kinematics(run_model, d)
        site[0] = d.site_xpos[site_id, :2]
        t = controls.t_grid
        for k in range(n):
            mid = trajectory.sample(path, arm, elbow=sc.elbow, t=[0.5 * (t[k] + t[k + 1])])
            d.ctrl[:] = closed_form.torques(mid.theta, mid.omega, mid.alpha, arm).total[0]
            mujoco.mj_step(run_model, d)
            # After an RK4 step site_xpos belongs to the last stage: recompute it.
            mujoco.mj_kinematics(run_model, d)
            site[k + 1] = d.site_xpos[site_id, :2]
        return site

    reference = harness()
    scratch = mujoco.MjData(run_model)
    samples = interleaved(
        {
            "harness": harness,
            "rollout": rollout_alone,
            "naive": naive_loop,
            "controls": lambda: plan.midpoint_controls(path, arm, elbow=sc.elbow, dt=dt),
            "sites": lambda: mujoco_sim.site_positions(run_model, reference.qpos, data=scratch),
        },
        rounds=rounds,
    )
    ms = {name: figure(s, unit="ms", scale=1e3) for name, s in samples.items()}
    per_step = {name: figure(samples[name], unit="us/step", scale=1e6 / n) for name in samples}
    h, r, nv = (ms[k]["value"] for k in ("harness", "rollout", "naive"))

    rolled = np.concatenate([initial_batch, rollout_alone()[0]])
    qpos_gap = float(np.abs(rolled[:, 1 : 1 + run_model.nq] - reference.qpos).max())
    site_gap = float(np.abs(naive_loop() - reference.site).max())
    return {
        "title": "Example 3A simulation stage vs mujoco.rollout alone",
        "size": {"steps": n, "dt_s": dt, "integrator": sc.integrator, "rounds": rounds},
        "figures": {
            "harness_stage": ms["harness"],
            "rollout_alone": ms["rollout"],
            "naive_python_loop": ms["naive"],
            "harness_part_controls": ms["controls"],
            "harness_part_site_recomputation": ms["sites"],
            "harness_stage_per_step": per_step["harness"],
            "rollout_alone_per_step": per_step["rollout"],
            "naive_python_loop_per_step": per_step["naive"],
        },
        "ratios": {
            "harness_over_rollout": ratio(h, r, "harness_stage / rollout_alone"),
            # The fastest rounds, least disturbed by other work on a shared machine.
            "harness_over_rollout_fastest": ratio(
                ms["harness"]["min"], ms["rollout"]["min"], "min harness_stage / min rollout_alone"
            ),
            "naive_over_rollout": ratio(nv, r, "naive_python_loop / rollout_alone"),
            "naive_over_harness": ratio(nv, h, "naive_python_loop / harness_stage"),
        },
        "targets": [target("harness_stage / rollout_alone", h / r, TARGET_RATIO, sense="<=")],
        "consistency": [
            consistency(
                "qpos: harness vs rollout alone",
                qpos_gap,
                0.0,
                unit="rad",
                reason="the same mujoco.rollout call on the same controls and initial state",
            ),
            consistency(
                "site: naive loop vs harness",
                site_gap,
                NAIVE_SITE_ATOL,
                unit="m",
                reason="same equations per midpoint vs vectorised; numpy's SIMD and scalar "
                "paths may differ by an ulp",
            ),
        ],
        "notes": [
            "rollout alone is the library call only: its model copy, MjData and initial "
            "state are made once outside the timing, which the harness stage pays every call "
            "(with the controls and the site recomputation)"
        ],
    }
