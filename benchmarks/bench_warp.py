"""MuJoCo Warp beside MuJoCo C on Example 3A: the float32 floor and the cost per step.

    python benchmarks/bench_warp.py     needs the warp extra (pip install '.[warp]'), ~1 min

Prints, in one run on the same controls (each step's midpoint torque held over it):

1. the max end-effector error against the book's path at dt = 4, 2, 1 ms, MuJoCo C
   (float64) and MuJoCo Warp (float32), RK4;
2. `mjw.inverse` against `mj_inverse` on the plan's states (max |difference| [N*m]);
3. the cost per step [ms]: MuJoCo C's `mujoco.rollout`, Warp with one world, and Warp
   with batched worlds (the cost per world-step).

Not a timed test; the numbers go to the terminal (and docs/engines.md by hand).
"""

from __future__ import annotations

import time

import numpy as np

from validate.engines import mujoco_arm, mujoco_model, mujoco_sim
from validate.engines import mujoco_warp as warp_engine
from validate.task import plan
from validate.task.scenario import default_model_path, load_named

BATCH = (1, 16, 64)
BATCH_STEPS = 100


def main() -> None:
    sc = load_named("example3a")
    model = mujoco_arm.load(default_model_path())
    facts = mujoco_arm.facts(model)
    print(warp_engine.info())
    print("dt [ms]   MuJoCo C max EE error [m]   MuJoCo Warp max EE error [m]   ms/step C, Warp")
    for dt in (0.004, 0.002, 0.001):
        run_plan = plan.build(sc.path, facts.arm, elbow=sc.elbow, dt=dt)
        s = run_plan.states
        ctrl = mujoco_arm.controls(model, run_plan.controls.ctrl)
        args = (model, s.theta[0], s.omega[0], ctrl)
        target = s.path.p[: run_plan.n_grid]
        t0 = time.perf_counter()
        c_run = mujoco_sim.simulate(*args, dt=dt, integrator="rk4")
        t1 = time.perf_counter()
        w_run = warp_engine.simulate(*args, dt=dt, integrator="rk4")
        t2 = time.perf_counter()
        c_err = np.linalg.norm(c_run.site - target, axis=1).max()
        w_err = np.linalg.norm(w_run.site - target, axis=1).max()
        n = len(ctrl)
        print(
            f"{1e3 * dt:7g}   {c_err:25.3g}   {w_err:28.3g}   "
            f"{1e3 * (t1 - t0) / n:.3g}, {1e3 * (t2 - t1) / n:.3g}"
        )
    s = plan.build(sc.path, facts.arm, elbow=sc.elbow, dt=sc.dt).states
    ours = warp_engine.inverse(model, s.theta, s.omega, s.alpha)
    theirs = mujoco_model.inverse(model, s.theta, s.omega, s.alpha).tau
    print(
        f"mjw.inverse vs mj_inverse over {len(ours)} states: max {np.abs(ours - theirs).max():.3g}"
        f" N*m on torques up to {np.abs(theirs).max():.4g} N*m"
    )
    run_plan = plan.build(sc.path, facts.arm, elbow=sc.elbow, dt=sc.dt)
    ctrl = mujoco_arm.controls(model, run_plan.controls.ctrl[:BATCH_STEPS])
    for nworld in BATCH:
        batch = np.repeat(ctrl[None], nworld, axis=0)
        t0 = time.perf_counter()
        warp_engine.simulate_batch(model, s.theta[0], s.omega[0], batch, dt=sc.dt, integrator="rk4")
        elapsed = time.perf_counter() - t0
        print(
            f"Warp, {nworld} worlds x {BATCH_STEPS} steps: {1e3 * elapsed / BATCH_STEPS:.3g} ms "
            f"a step, {1e3 * elapsed / BATCH_STEPS / nworld:.3g} ms a world-step"
        )


if __name__ == "__main__":
    main()
