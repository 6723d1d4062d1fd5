"""MuJoCo C and MuJoCo Warp side by side on one scenario (`python -m validate engines`).

Does Warp give the same physics as MuJoCo C on this task, and where does float32 stop it?
With the scenario's plan (:func:`validate.task.plan.build`; controls each step's midpoint
torque, held) both engines run:

- at the scenario's dt, the same controls: their state difference over time and each
  one's distance from the book's path;
- `mjw.inverse` against `mj_inverse` on the plan's states;
- an error-vs-dt sweep: the quick study's timesteps (25 to 1 ms of the task's time unit,
  :func:`validate.checks.convergence.study_dts`) and 4 dt, 2 dt, dt, dt/2, dt/4, so
  Warp's plateau shows. All Warp runs are one batched call (worlds at different dt
  stepping together: the cost is the finest run's steps); MuJoCo C runs each dt, and
  again with the controls rounded to float32, which attributes the floor: if that run
  keeps converging, the floor is Warp's float32 state and arithmetic, not its controls' precision.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from validate import provenance
from validate.arm import closed_form
from validate.arm.params import Arm
from validate.arrays import Decimation, FloatArray, decimation
from validate.checks import convergence, stability, tolerances_float32, verification
from validate.checks import engines as checks
from validate.checks import warnings as warning_checks
from validate.checks.check import Check, CheckId
from validate.checks.torques import parts_scale
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim, mujoco_warp
from validate.engines.mujoco_warp import EngineInfo
from validate.progress import Progress, none
from validate.provenance import Environment
from validate.results import Command, to_json
from validate.task import plan
from validate.task.scenario import Scenario
from validate.task.trajectory import JointTrajectory


@dataclass(frozen=True)
class SideSeries:
    """The two runs at the scenario's dt, on its step grid (n rows).

    Attributes:
        t: Step times [s], shape (n,).
        theta_diff: |theta_warp - theta_C| per joint [rad], shape (n, 2).
        ee_diff: |EE_warp - EE_C| [m], shape (n,).
        path_error_c, path_error_warp: Each engine's end effector's distance from the
            book's path point [m], shape (n,).
    """

    t: FloatArray
    theta_diff: FloatArray
    ee_diff: FloatArray
    path_error_c: FloatArray
    path_error_warp: FloatArray

    @functools.cached_property
    def decimation(self) -> Decimation:
        """At most arrays.MAX_ROWS rows, every column's extremes among them."""
        columns = [self.theta_diff, self.ee_diff, self.path_error_c, self.path_error_warp]
        return decimation(len(self.t), columns)

    def decimated(self) -> SideSeries:
        k = self.decimation.index
        return SideSeries(
            self.t[k], self.theta_diff[k], self.ee_diff[k], self.path_error_c[k],
            self.path_error_warp[k],
        )  # fmt: skip

    def json_fields(self) -> dict[str, Any]:
        view = self.decimated()
        return {
            "decimation": self.decimation,
            "t": view.t,
            "theta_diff_rad": view.theta_diff,
            "ee_diff_m": view.ee_diff,
            "path_error_c_m": view.path_error_c,
            "path_error_warp_m": view.path_error_warp,
        }


@dataclass(frozen=True)
class Sweep:
    """Max end-effector error from the book's path at each timestep, per engine.

    Attributes:
        dts: Timesteps [s], largest first.
        c, warp, c_float32_controls: Max |EE - path| [m] of MuJoCo C, MuJoCo Warp, and
            MuJoCo C driven by the controls rounded to float32, one per dt.
        expected_order: The integrator's order with held controls.
        observed_order_c, observed_order_warp: Slopes of log error vs log dt (Warp's over
            the timesteps coarser than its floor).
        floor_m: Warp's float32 floor [m] (:func:`validate.checks.engines.floor_value`),
            None when its error shrinks over the whole sweep.
        floor_dt: The timestep [s] below which Warp's error stops shrinking, or None.
        attribution: What sets the floor, in one sentence, from the three columns.
    """

    dts: tuple[float, ...]
    c: tuple[float, ...]
    warp: tuple[float, ...]
    c_float32_controls: tuple[float, ...]
    expected_order: int
    observed_order_c: float
    observed_order_warp: float
    floor_m: float | None
    floor_dt: float | None
    attribution: str


@dataclass(frozen=True)
class SideBySide:
    """Everything `python -m validate engines` found.

    Attributes:
        scenario, title: The scenario's name and title.
        dt: The scenario's timestep [s]. integrator, elbow: Its settings.
        engines: MuJoCo C's and MuJoCo Warp's records (version, precision, device).
        inverse_max_diff: max |mjw.inverse - mj_inverse| [N*m]; torque_scale: the largest
            torque or part [N*m].
        series: The runs at dt, whole (the JSON keeps at most arrays.MAX_ROWS rows).
        sweep: The error-vs-dt sweep of both engines.
        checks: The verdicts.
        environment: Versions and the model's hash.
    """

    scenario: str
    title: str
    dt: float
    integrator: str
    elbow: str
    engines: tuple[EngineInfo, EngineInfo]
    inverse_max_diff: float
    torque_scale: float
    series: SideSeries
    sweep: Sweep
    checks: tuple[Check, ...]
    environment: Environment

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def to_json(self) -> str:
        return to_json(self)

    def json_fields(self) -> dict[str, Any]:
        return {
            "command": Command.ENGINES,
            "passed": self.passed,
            "settings": {
                "scenario": self.scenario, "title": self.title, "dt": self.dt,
                "integrator": self.integrator, "elbow": self.elbow,
                "controls": plan.HELD_CONTROLS,
            },
            "engines": self.engines,
            "checks": self.checks,
            "inverse": {"max_diff_Nm": self.inverse_max_diff, "torque_scale_Nm": self.torque_scale},
            "sweep": self.sweep,
            "series": self.series,
            "environment": self.environment,
        }  # fmt: skip


def sweep_dts(scenario: Scenario) -> tuple[float, ...]:
    """The sweep's timesteps [s], largest first: the quick study's (25 to 1 ms of the task's
    time unit) with the scenario's 4 dt, 2 dt, dt, dt/2 and dt/4 (those that divide the
    task's times): the run's neighbours on both sides, so the finer end shows a floor."""
    unit = convergence.time_unit(scenario.path, scenario.arm)
    study = convergence.study_dts(scenario.path, scenario.dt, unit)
    wanted = [*study, *(scenario.dt * f for f in (4, 2, 1, 0.5, 0.25))]
    kept: list[float] = []
    for h in sorted(wanted, reverse=True):
        if not kept or h < kept[-1] * (1 - plan.GRID_RTOL):
            kept.append(h)
    return plan.dividing(scenario.path, kept)


def run(
    scenario: Scenario,
    *,
    model_path: Path,
    dts: Sequence[float] | None = None,
    warp_model_path: Path | None = None,
    progress: Progress = none,
) -> SideBySide:
    """Runs MuJoCo C and MuJoCo Warp side by side on `scenario`.

    Args:
        scenario: The task and its dt, integrator and elbow.
        model_path: The MJCF arm both engines run.
        dts: The sweep's timesteps [s], largest first (default :func:`sweep_dts`); the
            scenario's dt is added when missing.
        warp_model_path: A different MJCF for Warp only (None: the same file): what the
            negative tests use to show that the checks tell two models apart.
        progress: Told each engine's runs and the inverse dynamics as they start.

    Raises:
        ValidateError: without the warp extra, a bad model file or a task the arm cannot
            follow.
    """
    mujoco_warp.require()
    model = mujoco_arm.load(model_path)
    warp_model = model if warp_model_path is None else mujoco_arm.load(warp_model_path)
    arm = mujoco_arm.facts(model).arm
    sc = scenario
    p = plan.build(sc.path, arm, elbow=sc.elbow, dt=sc.dt)
    s = p.states
    steps = list(sweep_dts(sc) if dts is None else dts)
    if not any(abs(h - sc.dt) <= plan.GRID_RTOL * sc.dt for h in steps):
        steps = sorted([*steps, sc.dt], reverse=True)
    at_dt = min(range(len(steps)), key=lambda i: abs(steps[i] - sc.dt))
    ctrls = [
        mujoco_arm.controls(model, plan.midpoint_controls(sc.path, arm, elbow=sc.elbow, dt=h).ctrl)
        for h in steps
    ]
    q0, qd0 = s.theta[0], s.omega[0]
    total = 2 * len(steps) + 2  # Warp's batch, C's runs twice, the inverse dynamics
    progress(f"MuJoCo Warp, {len(steps)} timesteps batched", 0, total)
    warp_runs = mujoco_warp.simulate_refined(
        warp_model, q0, qd0, ctrls, dts=steps, integrator=sc.integrator
    )

    def c_runs_of(which: str, first: int, of: Sequence[FloatArray]) -> list[mujoco_sim.Rollout]:
        found = []
        for k, (ctrl, h) in enumerate(zip(of, steps, strict=True)):
            progress(f"{which} at dt = {h * 1e3:g} ms", first + k, total)
            found.append(mujoco_sim.simulate(model, q0, qd0, ctrl, dt=h, integrator=sc.integrator))
        return found

    c_runs = c_runs_of("MuJoCo C", 1, ctrls)
    # The controls as Warp holds them (float32), back in float64: C with Warp's controls.
    c32_runs = c_runs_of(
        "MuJoCo C, float32 controls", 1 + len(steps),
        [c.astype(np.float32).astype(float) for c in ctrls],
    )  # fmt: skip

    def path_error(r: mujoco_sim.Rollout, h: float) -> FloatArray:
        target = sc.path.sample(plan.step_grid(sc.path, h)).p
        return np.asarray(np.linalg.norm(r.site - target, axis=1))

    def errors(runs: Sequence[mujoco_sim.Rollout]) -> tuple[float, ...]:
        return tuple(float(path_error(r, h).max()) for r, h in zip(runs, steps, strict=True))

    c_r, w_r = c_runs[at_dt], warp_runs[at_dt]
    series = SideSeries(
        t=p.t_grid,
        theta_diff=np.abs(w_r.qpos - c_r.qpos),
        ee_diff=np.asarray(np.linalg.norm(w_r.site - c_r.site, axis=1)),
        path_error_c=path_error(c_r, sc.dt),
        path_error_warp=path_error(w_r, sc.dt),
    )
    sweep = _sweep(
        tuple(steps), errors(c_runs), errors(warp_runs), errors(c32_runs),
        expected=verification.TRACKING_ORDER[sc.integrator],
    )  # fmt: skip
    progress("inverse dynamics, both engines", total - 1, total)
    inverse_c = mujoco_model.inverse(model, s.theta, s.omega, s.alpha)
    tau_c = inverse_c.tau
    tau_w = mujoco_warp.inverse(warp_model, s.theta, s.omega, s.alpha)
    # Every simulation judged like a run's: MuJoCo C's warnings (Warp raises none; a
    # diverging Warp run shows as non-finite or huge states, which its Rollout finds).
    named = (("MuJoCo C", c_runs), ("MuJoCo C on float32 controls", c32_runs), ("Warp", warp_runs))
    runs = [(f"{who} at dt = {h:g} s", r.divergence)
            for who, rs in named for r, h in zip(rs, steps, strict=True)]  # fmt: skip
    found_warnings = tuple(dict.fromkeys(w for _, rs in named for r in rs for w in r.warnings))
    scale = parts_scale(closed_form.torques(s.theta, s.omega, s.alpha, arm))
    found = (
        checks.inverse_agreement(
            tau_c, tau_w, s.t, tol=tolerances_float32.float32_torque_tolerance(scale)
        ),
        *_state_checks(series, s, arm=arm, duration=sc.duration),
        checks.order_above_floor(
            sweep.dts, sweep.warp, expected=sweep.expected_order,
            index=None if sweep.floor_dt is None else sweep.dts.index(sweep.floor_dt),
            floor=sweep.floor_m,
        )[0],
        warning_checks.mujoco_warnings(inverse_c.warnings + found_warnings),
        stability.simulation_stable(runs),
    )  # fmt: skip
    return SideBySide(
        scenario=sc.name, title=sc.title, dt=sc.dt, integrator=sc.integrator, elbow=sc.elbow,
        engines=(mujoco_warp.mujoco_c_info(), mujoco_warp.info()),
        inverse_max_diff=float(np.abs(tau_w - tau_c).max()), torque_scale=scale,
        series=series, sweep=sweep, checks=found,
        environment=provenance.environment(model_path),
    )  # fmt: skip


def _state_checks(
    series: SideSeries, states: JointTrajectory, *, arm: Arm, duration: float
) -> tuple[Check, Check]:
    """The joint-angle and end-effector differences against their float32 bounds.

    Args:
        series: The two runs at dt. states: The plan's commanded motion (its scales).
        arm: The model's arm (l1, l2 [m], g [m/s^2]). duration: The move's T [s].
    """
    steps = len(series.t) - 1
    growth = tolerances_float32.open_loop_growth(duration, arm.l1 + arm.l2, arm.g)
    # The angles' scale: the largest angle, plus the angle the largest rate sweeps over
    # the move (a rate's rounding integrates into the angle).
    scale = float(np.abs(states.theta).max()) + float(np.abs(states.omega).max()) * duration
    bound = tolerances_float32.float32_state_difference(scale, steps, growth)
    # |J dtheta| <= l1 |dtheta1| + l2 |dtheta1 + dtheta2| <= (l1 + 2 l2) max |dtheta_j|.
    lever = arm.l1 + 2 * arm.l2
    what = (
        f"exp(sqrt(g/l) T) = {growth:.3g} x {steps} steps x 2^-24 x the angles' scale "
        f"max |theta| + T max |omega| = {scale:.3g} rad"
    )
    theta_tol = tolerances_float32.float32_engines_tolerance(
        bound, "rad", f"{what} = {bound:.3g} rad"
    )
    ee_tol = tolerances_float32.float32_engines_tolerance(
        lever * bound, "m", f"(l1 + 2 l2) = {lever:.3g} m x ({what}) = {lever * bound:.3g} m"
    )
    return (
        checks.state_difference(
            CheckId.ENGINES_THETA, series.theta_diff, series.t, tol=theta_tol,
            what="the joint angles",
        ),
        checks.state_difference(
            CheckId.ENGINES_EE, series.ee_diff, series.t, tol=ee_tol, what="the end effector"
        ),
    )  # fmt: skip


def _sweep(
    dts: tuple[float, ...],
    c: tuple[float, ...],
    warp: tuple[float, ...],
    c32: tuple[float, ...],
    *,
    expected: int,
) -> Sweep:
    index = checks.floor_index(dts, warp, order=expected)
    floor = checks.floor_value(warp, index)
    _, order_warp = checks.order_above_floor(dts, warp, expected=expected, index=index, floor=floor)
    order_c, _, _ = checks.observed_order(dts, c, floor=0.0)
    return Sweep(
        dts=dts, c=c, warp=warp, c_float32_controls=c32, expected_order=expected,
        observed_order_c=order_c, observed_order_warp=order_warp, floor_m=floor,
        floor_dt=None if index is None else dts[index],
        attribution=_attribution(dts, c32, index, floor, expected),
    )  # fmt: skip


def _attribution(
    dts: tuple[float, ...],
    c32: tuple[float, ...],
    index: int | None,
    floor: float | None,
    expected: int,
) -> str:
    """Whose precision sets Warp's floor, by the run of C with float32 controls."""
    if index is None or floor is None:
        return "no float32 floor in this sweep: Warp's error shrinks at every timestep"
    c32_index = checks.floor_index(dts, c32, order=expected)
    below = f"{c32[-1]:.3g} m at dt = {1e3 * dts[-1]:g} ms"
    if (c32_index is None or c32_index > index) and c32[-1] < floor:
        return (
            f"Warp's float32 state and arithmetic: MuJoCo C driven by the same controls "
            f"rounded to float32 keeps converging below the floor ({below}), so the "
            "controls' precision does not set it"
        )
    return (
        f"the controls' float32 precision: MuJoCo C driven by them stops converging too ({below})"
    )
