"""Item 7: MuJoCo Warp beside MuJoCo C on Example 3A, the cost per step and float32's numbers.

Needs the warp extra (`pip install '.[warp]'`); without it the item is recorded as not
available, with a note, and the other items run as before. On the same controls (each
step's midpoint torque held over it), RK4, measured side by side in the same rounds:

* MuJoCo C: `mujoco_sim.simulate` (one `mujoco.rollout`) over the whole run at dt = 1 ms;
* MuJoCo Warp, one world: `mujoco_warp.simulate` over the run's first steps;
* MuJoCo Warp, batched: `mujoco_warp.simulate_batch` with 16 and 64 worlds over the same
  steps (every world the same controls), whose cost per world-step is the cost of a
  step over the worlds.

Each Warp call includes what the harness pays per call (model and data to the device,
the site recomputed by MuJoCo C); the figures are per step. Untimed, once: the max
end-effector error against the book's path at dt = 4, 2 and 1 ms in both engines (Warp's
three timesteps as three worlds stepping together, `mujoco_warp.simulate_refined`, which
computes the single runs' states bit for bit), and `mjw.inverse` against `mj_inverse`
on the plan's states.
"""

from __future__ import annotations

import mujoco
import numpy as np
from bench_common import Record, consistency, figure, interleaved, ratio

from validate.arm import closed_form
from validate.arm.params import Arm
from validate.checks import tolerances_float32
from validate.checks.torques import parts_scale
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim
from validate.engines import mujoco_warp as warp_engine
from validate.task import plan, scenario

TITLE = "MuJoCo Warp (float32, one world and batched) vs MuJoCo C on Example 3A"
WORLDS = (16, 64)
# The float32 study's timesteps [s]: full, then --quick (fewer steps, the same shape).
ACCURACY_DTS = {"full": (0.004, 0.002, 0.001), "quick": (0.02, 0.01, 0.005)}


def unavailable() -> Record:
    """The item's record without the warp extra: skipped, saying why and how to run it."""
    return {
        "title": TITLE,
        "available": False,
        "size": {},
        "figures": {},
        "ratios": {},
        "targets": [],
        "consistency": [],
        "notes": [
            f"skipped: MuJoCo Warp is not installed ({warp_engine.INSTALL}); with it, "
            "`python benchmarks/bench.py --only warp` measures this item into the results"
        ],
    }


def run(*, quick: bool, rounds: int, steps: int) -> Record:
    """Times MuJoCo C and Warp (1, 16, 64 worlds) per step; float32's errors and inverse.

    Args:
        quick: Reduced sizes (the float32 study at 20, 10 and 5 ms).
        rounds: Timed rounds of every variant.
        steps: Steps of each Warp run (MuJoCo C runs the whole 1000-step run).
    """
    if not warp_engine.available():
        return unavailable()
    sc = scenario.load_named("example3a")
    model = mujoco_arm.load(scenario.default_model_path())
    arm = mujoco_arm.facts(model).arm
    run_plan = plan.build(sc.path, arm, elbow=sc.elbow, dt=sc.dt)
    s = run_plan.states
    q0, qd0 = s.theta[0], s.omega[0]
    ctrl = mujoco_arm.controls(model, run_plan.controls.ctrl)
    short = ctrl[:steps]
    batches = {n: np.repeat(short[None], n, axis=0) for n in WORLDS}

    def c_run() -> mujoco_sim.Rollout:
        return mujoco_sim.simulate(model, q0, qd0, ctrl, dt=sc.dt, integrator="rk4")

    def warp_run() -> mujoco_sim.Rollout:
        return warp_engine.simulate(model, q0, qd0, short, dt=sc.dt, integrator="rk4")

    def warp_batch(n: int) -> tuple[mujoco_sim.Rollout, ...]:
        return warp_engine.simulate_batch(model, q0, qd0, batches[n], dt=sc.dt, integrator="rk4")

    variants = {"mujoco_c": c_run, "warp_1_world": warp_run}
    variants |= {f"warp_{n}_worlds": (lambda n=n: warp_batch(n)) for n in WORLDS}
    # The first Warp call of a process loads its kernels: the warm-up round takes it.
    samples = interleaved(variants, rounds=rounds)
    # MuJoCo C runs the whole run, every Warp variant its first `steps`.
    figures = {
        f"{name}_per_step": figure(
            samples[name], unit="ms/step", scale=1e3 / (len(ctrl) if name == "mujoco_c" else steps)
        )
        for name in variants
    }
    for n in WORLDS:
        figures[f"warp_{n}_worlds_per_world_step"] = figure(
            samples[f"warp_{n}_worlds"], unit="ms/world-step", scale=1e3 / (steps * n)
        )
    c = figures["mujoco_c_per_step"]["value"]
    one = figures["warp_1_world_per_step"]["value"]
    ratios = {"warp_1_world_over_mujoco_c": ratio(one, c, "warp_1_world / mujoco_c, per step")}
    for n in WORLDS:
        world_step = figures[f"warp_{n}_worlds_per_world_step"]["value"]
        ratios[f"warp_{n}_worlds_over_mujoco_c"] = ratio(
            world_step, c, f"warp_{n}_worlds per world-step / mujoco_c per step"
        )
        ratios[f"warp_{n}_worlds_over_1_world"] = ratio(
            figures[f"warp_{n}_worlds_per_step"]["value"],
            one,
            f"warp_{n}_worlds / warp_1_world, per step",
        )

    alone = warp_run()
    batch_gap = max(float(np.abs(r.qpos - alone.qpos).max()) for n in WORLDS for r in warp_batch(n))
    dts = ACCURACY_DTS["quick" if quick else "full"]
    c_errors, warp_errors = _errors(model, sc, arm, dts)
    scale = parts_scale(closed_form.torques(s.theta, s.omega, s.alpha, arm))
    ours = warp_engine.inverse(model, s.theta, s.omega, s.alpha)
    theirs = mujoco_model.inverse(model, s.theta, s.omega, s.alpha).tau
    inverse_gap = float(np.abs(ours - theirs).max())
    info = warp_engine.info()
    return {
        "title": TITLE,
        "available": True,
        "size": {
            "engine": info.version,
            "device": info.device,
            "precision": info.precision,
            "dt_s": sc.dt,
            "mujoco_c_steps": len(ctrl),
            "warp_steps": steps,
            "worlds": [1, *WORLDS],
            "rounds": rounds,
        },
        "figures": figures,
        "ratios": ratios,
        "targets": [],
        "float32": {
            "dts_s": list(dts),
            "mujoco_c_max_ee_error_m": c_errors,
            "warp_max_ee_error_m": warp_errors,
            "inverse_states": len(s.t),
            "inverse_max_abs_diff_n_m": inverse_gap,
            "inverse_max_abs_torque_n_m": float(np.abs(theirs).max()),
        },
        "consistency": [
            consistency(
                "qpos: Warp's 16 and 64 worlds vs one world",
                batch_gap,
                0.0,
                unit="rad",
                reason="every world runs the same controls from the same state, and Warp "
                "computes each world alone",
            ),
            consistency(
                "torque: mjw.inverse vs mj_inverse",
                inverse_gap,
                tolerances_float32.float32_torque_tolerance(scale).value,
                unit="N*m",
                reason="the harness's float32 torque bound (tolerances."
                "float32_torque_tolerance of the largest torque or part)",
            ),
        ],
        "notes": [
            f"Warp on its {info.device} device runs the first {steps} steps of the run, "
            f"MuJoCo C all {len(ctrl)}; each figure is per step, with the call's fixed costs "
            "(MuJoCo C: a new MjData; Warp: the model and data put on the device) spread "
            "over its steps",
        ],
    }


def _errors(
    model: mujoco.MjModel, sc: scenario.Scenario, arm: Arm, dts: tuple[float, ...]
) -> tuple[list[float], list[float]]:
    """Max end-effector error [m] from the book's path at each dt: MuJoCo C's, then Warp's."""
    plans = [plan.build(sc.path, arm, elbow=sc.elbow, dt=dt) for dt in dts]
    q0, qd0 = plans[0].states.theta[0], plans[0].states.omega[0]
    controls = [mujoco_arm.controls(model, p.controls.ctrl) for p in plans]
    warp_runs = warp_engine.simulate_refined(model, q0, qd0, controls, dts=dts, integrator="rk4")
    c_errors, warp_errors = [], []
    for p, ctrl, w, dt in zip(plans, controls, warp_runs, dts, strict=True):
        target = p.states.path.p[: p.n_grid]
        c = mujoco_sim.simulate(model, q0, qd0, ctrl, dt=dt, integrator="rk4")
        c_errors.append(float(np.linalg.norm(c.site - target, axis=1).max()))
        warp_errors.append(float(np.linalg.norm(w.site - target, axis=1).max()))
    return c_errors, warp_errors
