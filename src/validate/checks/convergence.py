"""Convergence study: the observed order of accuracy of each way of simulating the path.

The commanded path is a manufactured solution: the exact motion is known, so the error
of a run is measured, not guessed. Each variant runs at timesteps that are fixed shares
of the task's time unit, its duration T unless gravity makes it slow (STEP_FRACTIONS,
:func:`time_unit`; each divides the duration and every switch time, so no step straddles a
jump of the acceleration), so a move of any duration, length or speed is judged at the same
dt/T, against a round-off floor of its own coordinates; its
error is the largest distance of the simulated end effector from the commanded point
over the step times, and its observed order is the least-squares slope of log(error)
against log(dt).

The variants, and the order theory gives each:

* MuJoCo's Euler (semi-implicit) and implicitfast, torque held at each step's midpoint: 1.
* MuJoCo's RK4, torque held at the step's start: 1 (see EXPLANATION).
* MuJoCo's RK4, torque held at the step's midpoint (the midpoint rule): 2.
* MuJoCo's RK4 with the torque of each stage's own time, set by `mjcb_control`: 4.
* The harness's reference integrator, classical RK4 over MuJoCo's `mj_forward`
  accelerations with the exact stage torques: 4.

At a stage on a switch time the torque is the one-sided limit from inside the step.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

import numpy as np

from validate.arm.params import Arm
from validate.checks import study_warp, tolerances
from validate.checks.check import Check, CheckId, Tolerance, convergence_order_id, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.study import (
    ACCURACY_FRACTION,
    BOOK_GRAVITY_TIMES,
    COARSE_FRACTIONS,
    CONTINUOUS_TIME,
    FOURTH_ORDER_FINEST_FRACTION,
    FOURTH_ORDER_SPAN,
    MIN_FIT_POINTS,
    QUICK_FRACTIONS,
    STEP_FRACTIONS,
    STEPS_PER_PIECE,
    VARIANTS,
    ConvergenceStudy,
    VariantResult,
    observed_order,
)
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim, reference_rk4
from validate.engines.engine import DEFAULT, Engine
from validate.engines.runs import Divergence, Rollout
from validate.progress import Progress, none
from validate.task import plan, trajectory
from validate.task.path import StraightLinePath


def run(
    model: mujoco_model.Model,
    path: StraightLinePath,
    arm: Arm,
    *,
    elbow: str,
    dts: tuple[float, ...],
    unit: float,
    coarse: int = len(COARSE_FRACTIONS),
    engine: Engine = DEFAULT,
    ran: Mapping[str, Sequence[Rollout]] | None = None,
    progress: Progress = none,
) -> ConvergenceStudy:
    """Runs every variant at every timestep (`progress` told each timestep on MuJoCo C).

    Args:
        model: The compiled arm.
        path: The commanded motion.
        arm: Parameters of the torques (the model's, so only the integration is tested).
        elbow: Inverse-kinematics branch.
        dts: Timesteps [s], largest first (:func:`study_dts`); those that do not divide the
            duration and every switch time are left out.
        unit: The task's time unit [s] (:func:`time_unit`, of the scenario's arm).
        coarse: How many of the first `dts` enter the fourth-order fits only.
        engine: The engine; on a float32 one (MuJoCo Warp) the held-control variants,
            batched over worlds and fitted above float32's floor
            (:mod:`validate.checks.study_warp`).
        ran: On Warp, the rollouts of an integrator's study worlds that the run's own
            launch already made (pipeline.gather), by integrator.

    Raises:
        ValidateError: a path the arm cannot follow, or too few usable steps to fit
            (:func:`require_fit`).
    """
    dts, coarse_steps = require_fit(path, dts, unit=unit, coarse=coarse)
    if engine.float32:
        return study_warp.run(
            model, path, arm, elbow=elbow, dts=dts, coarse_steps=coarse_steps,
            scale=path.position_scale, unit=unit, ran=ran,
        )  # fmt: skip
    floor = study_floor(path, dts)
    start = trajectory.sample(path, arm, elbow=elbow, t=[0.0])
    q0, qd0 = start.theta[0], start.omega[0]
    held = [v for v in VARIANTS if v.controls != "stages"]
    errors: dict[str, list[float]] = {v.key: [] for v in VARIANTS}
    found: dict[str, list[str]] = {v.key: [] for v in VARIANTS}
    diverged: dict[str, list[Divergence | None]] = {v.key: [] for v in VARIANTS}
    for k, dt in enumerate(dts):
        progress(f"every variant at dt = {dt * 1e3:g} ms", k, len(dts))
        t_grid = plan.step_grid(path, dt)
        # Per-joint torques as per-actuator controls: every run below feeds them to ctrl.
        stages = tuple(
            mujoco_arm.controls(model, tau)
            for tau in plan.stage_torques(path, arm, elbow=elbow, t_grid=t_grid)
        )
        p_cmd = path.sample(t_grid).p
        held_ctrl = {"start": stages[0], "midpoint": stages[1]}
        runs = mujoco_sim.simulate_batch(
            model, q0, qd0, np.stack([held_ctrl[v.controls] for v in held]),
            dt=dt, integrators=[v.integrator for v in held],
        )  # fmt: skip
        sites = dict(zip((v.key for v in held), runs, strict=True))
        sites["rk4_mjcb_control"] = mujoco_sim.simulate_stage_torques(
            model, q0, qd0, *stages, dt=dt
        )
        sites["reference_rk4"] = reference_rk4.reference_rollout(model, q0, qd0, *stages, dt=dt)
        for key, r in sites.items():
            # A diverged run holds NaN from its divergence on: its error is NaN.
            errors[key].append(float(np.linalg.norm(r.site - p_cmd, axis=1).max()))
            found[key].extend(w for w in r.warnings if w not in found[key])
            diverged[key].append(r.divergence)
    results = []
    for v in VARIANTS:
        use = tuple(v.expected_order >= 4 or not c for c in coarse_steps)
        order, fitted, residual = observed_order(dts, tuple(errors[v.key]), floor=floor, use=use)
        runs_of_v = (tuple(errors[v.key]), order, fitted, residual, tuple(found[v.key]))
        results.append(VariantResult(v, *runs_of_v, divergences=tuple(diverged[v.key])))
    return ConvergenceStudy(
        dts=tuple(dts), results=tuple(results), roundoff_floor_m=floor, unit_s=unit
    )


def time_unit(path: StraightLinePath, arm: Arm) -> float:
    """The time [s] of which the study's steps are shares: the duration T, or, for a task
    slower under gravity than the book's, the duration of the book-like move of its arm.

    sqrt(g / l) T with l = l1 + l2 measures how far an error may grow open loop under
    gravity over the move; the study's fractions were set where it is the book's
    BOOK_GRAVITY_TIMES (see study.py beside it). A task at or below it gets T; a slower
    one the time in which its arm reaches the book's value, BOOK_GRAVITY_TIMES
    sqrt(l / g), 1 s for the shipped 1 m arms and 10 s for 100 m links.

    Args:
        path: The task (its duration T [s]).
        arm: The scenario's arm (l1, l2 [m], g [m/s^2]).
    """
    book_like = BOOK_GRAVITY_TIMES * math.sqrt((arm.l1 + arm.l2) / arm.g)
    # Within the grid's tolerance of T (Example 3A, the 100 m arm in 10 s) it is T, so
    # their steps are T times the fractions exactly.
    return path.duration if path.duration <= book_like * (1 + plan.GRID_RTOL) else book_like


def study_dts(
    path: StraightLinePath,
    dt: float,
    unit: float,
    fractions: tuple[float, ...] = QUICK_FRACTIONS,
) -> tuple[float, ...]:
    """Distinct timesteps [s] near `fractions` of `unit` that divide every time of the task,
    one per fraction (:func:`validate.task.plan.study_steps`), none coarser than
    1/STEPS_PER_PIECE of the task's shortest smooth piece (its asymptotic range).

    Args:
        path: The task. dt: Its timestep [s], which divides its times.
        unit: Its time unit [s] (:func:`time_unit`).
        fractions: Shares of the unit, largest first: QUICK_FRACTIONS (a run's depth
            stage) or STEP_FRACTIONS (`python -m validate convergence`).

    Returns:
        Example 3A (unit T = 1 s) gets the fractions themselves in seconds, 25 to 1 ms; a
        100 m arm in 10 s 250 to 10 ms.
    """
    coarsest = plan.shortest_piece(path) / STEPS_PER_PIECE  # asymptotic on every piece
    return plan.study_steps(path, dt, _of(unit, fractions), coarsest=coarsest)


def _of(unit: float, fractions: tuple[float, ...]) -> tuple[float, ...]:
    # unit * f: exactly f [s] for a 1 s unit, so Example 3A's steps are the literals.
    return tuple(unit * f for f in fractions)


def study_floor(path: StraightLinePath, dts: tuple[float, ...]) -> float:
    """The round-off floor [m] of a study at `dts` [s]: 10 N eps X, X the path's largest
    coordinate [m] and N the steps of the finest run, the most any run of it takes (see
    study.py beside MIN_FIT_POINTS); 3.3e-12 m for Example 3A's quick study."""
    return tolerances.roundoff_floor(path.position_scale, round(path.duration / min(dts)))


def require_fit(
    path: StraightLinePath,
    dts: tuple[float, ...],
    *,
    unit: float,
    coarse: int = len(COARSE_FRACTIONS),
) -> tuple[tuple[float, ...], tuple[bool, ...]]:
    """The usable steps of `dts` [s] and which of them are coarse (fitted for fourth order
    only), refused before anything runs when too few to fit.

    Each order is a fit over at least MIN_FIT_POINTS errors above the round-off floor. The
    fourth-order runs approach the floor below FOURTH_ORDER_FINEST_FRACTION of the time
    `unit` [s] (2.5 ms for Example 3A), so their fits need MIN_FIT_POINTS usable steps at
    least that coarse; the lower orders are fitted on the steps after the first `coarse`,
    and need MIN_FIT_POINTS of those. A study without them could only fail its order checks
    as NaN: that is bad input (the task's times allow too few steps), not a failed check.

    Raises:
        ValidateError: naming the steps the task allows and what to change.
    """
    return plan.require_steps(
        path, dts, coarse=coarse, points=MIN_FIT_POINTS,
        finest=unit * FOURTH_ORDER_FINEST_FRACTION, grid=_of(unit, QUICK_FRACTIONS),
        unit=unit, per_piece=STEPS_PER_PIECE, span=FOURTH_ORDER_SPAN,
    )  # fmt: skip


def require_quick_study(path: StraightLinePath, arm: Arm, dt: float) -> None:
    """Refuses, before anything runs, a task whose quick study (a run's depth stage, at
    :func:`study_dts`) has too few steps to fit; see :func:`require_fit`.

    Args:
        path: The task. arm: The scenario's arm (:func:`time_unit`). dt: Its step [s].
    """
    unit = time_unit(path, arm)
    require_fit(path, study_dts(path, dt, unit), unit=unit)


def require_full_study(path: StraightLinePath, arm: Arm, dt: float) -> tuple[float, ...]:
    """The full study's steps [s] (STEP_FRACTIONS of the time unit), refused before anything
    runs when too few to fit; see :func:`require_quick_study`."""
    unit = time_unit(path, arm)
    dts = study_dts(path, dt, unit, STEP_FRACTIONS)
    require_fit(path, dts, unit=unit)
    return dts


# Samples per smooth piece of the motion for its fifth derivative: central differences of
# the acceleration over 1/2000 of the piece leave O(delta^2) of theta^(7) (under 1e-6 of
# theta^(5) on the shipped tasks) and eps |alpha| / delta^3 of round-off (1e-6 of it).
DERIVATIVE_SAMPLES = 2001


def fifth_derivative(path: StraightLinePath, arm: Arm, *, elbow: str) -> float:
    """max |theta^(5)| [rad/s^5] of the commanded joint motion, over each smooth piece of it
    (between switch times, one-sided at their ends): the acceleration (2.14) differenced
    three times (np.gradient, second-order edges)."""
    edges = (0.0, *path.switch_times, path.duration)
    found = 0.0
    for a, b in itertools.pairwise(edges):
        t = np.linspace(a, b, DERIVATIVE_SAMPLES)
        side = np.where(t < 0.5 * (a + b), 1, -1)
        d = trajectory.sample(path, arm, elbow=elbow, t=t, side=side).alpha
        for _ in range(3):
            d = np.gradient(d, t, axis=0, edge_order=2)
        found = max(found, float(np.abs(d).max()))
    return found


def continuous_time_truncation(path: StraightLinePath, arm: Arm, *, elbow: str, dt: float) -> float:
    """The task's a-priori fourth-order error [m] of an RK4 run at step `dt` [s]: the first
    Taylor term RK4 leaves, dt^5 |theta^(5)| / 5! a step, over T / dt steps, at the end
    effector through the reach l1 + l2 (tolerances.TAYLOR_FIFTH): 2.7e-11 m for Example
    3A at 1 ms, 1.5e-7 m for a 2 m path 0.3 m from the base."""
    theta5 = fifth_derivative(path, arm, elbow=elbow)
    return (arm.l1 + arm.l2) * path.duration * dt**4 * theta5 / tolerances.TAYLOR_FIFTH


def checks_of(
    study: ConvergenceStudy,
    path: StraightLinePath,
    arm: Arm | None = None,
    *,
    elbow: str = "pos",
) -> tuple[Check, ...]:
    """One order check per variant, and the continuous-time runs' accuracy at 1/1000 of
    the study's time unit (T/1000 unless gravity makes the task slow: :func:`time_unit`).

    Args:
        study: From :func:`run`.
        path: The task it ran (its length and coordinates set the bound).
        arm: The arm of its torques and IK, whose joint motion sets the a-priori
            fourth-order term of the bound (:func:`continuous_time_truncation`); None: the
            per-metre bound alone. elbow: Its inverse-kinematics branch.
    """
    found = []
    span = f"{study.dts[0] * 1e3:g} to {study.dts[-1] * 1e3:g} ms" if study.dts else "none usable"
    for r in study.results:
        used = sum(r.fitted)
        if np.isfinite(r.observed_order):
            steps = [(h, e) for h, e, f in zip(study.dts, r.errors, r.fitted, strict=True) if f]
            detail = (
                f"observed {r.observed_order:.3f}, expected {r.variant.expected_order}: fit over "
                f"{used} of {len(study.dts)} timesteps ({steps[0][0] * 1e3:g} to "
                f"{steps[-1][0] * 1e3:g} ms of {span}), error {steps[0][1]:.3g} m down to "
                f"{steps[-1][1]:.3g} m"
            )
        else:
            detail = (
                f"only {used} of {len(study.dts)} errors ({span}) stand above the round-off "
                f"floor {study.roundoff_floor_m:g} m: at least {MIN_FIT_POINTS} are needed"
            )
        if r.floor_from_dt is not None:
            detail += study_warp.floor_note(study, r)
        if r.warnings:
            detail += f"; MuJoCo warned: {'; '.join(r.warnings)}"
        unstable = [f"{dt:g} s" for dt, d in zip(study.dts, r.divergences, strict=False) if d]
        if unstable:
            detail += f"; the runs at dt = {', '.join(unstable)} diverged (see simulation: stable)"
        found.append(
            convergence_order(
                r.variant.label, r.observed_order, r.variant.expected_order, detail=detail
            )
        )
    if not all(study.has(key) for key in CONTINUOUS_TIME):
        return tuple(found)  # on Warp: not run (study.NOT_RUN_REASON says why)
    # The study's step nearest 1/1000 of the time unit (exactly that unless the task's
    # switch times forbid it; the fourth-order error at a step within a few per cent of it
    # differs by less than the round-off floor). A 1 s unit's is 1 ms, the check's name.
    accuracy_dt = study.unit_s * ACCURACY_FRACTION
    near = study.accuracy_dt
    at_1ms = {key: study.error_at(key, near) for key in CONTINUOUS_TIME}
    if abs(near - accuracy_dt) > plan.GRID_RTOL * accuracy_dt:
        where = f" (at dt = {near * 1e3:.4g} ms, the study's nearest to unit/1000)"
    else:  # the check's name says 1 ms; any other unit/1000 is named
        where = "" if near == 0.001 else f" (at dt = unit/1000 = {near * 1e3:.4g} ms)"
    n_near = round(path.duration / near)
    truncation = 0.0 if arm is None else continuous_time_truncation(path, arm, elbow=elbow, dt=near)
    tol = tolerances.continuous_time_tolerance(path.length, path.position_scale, n_near, truncation)
    found.append(
        continuous_time_accuracy(
            float(np.max(list(at_1ms.values()))),  # NaN (a diverged run) must not be skipped
            tol,
            detail=", ".join(
                f"{study.result(key).variant.label} {e:.3g} m" for key, e in at_1ms.items()
            )
            + where,
        )
    )
    return tuple(found)


def convergence_order(label: str, observed: float, expected: int, *, detail: str) -> Check:
    """Observed order of accuracy of one variant against theory's."""
    return make_check(
        convergence_order_id(label),
        abs(observed - expected),
        tolerances.ORDER,
        meaning=f"the error of '{label}' shrinks as dt^{expected}, as theory says",
        detail=detail,
    )


def continuous_time_accuracy(value: float, tol: Tolerance, *, detail: str) -> Check:
    """Both continuous-time runs at dt = unit/1000: their larger error [m] against `tol`."""
    return make_check(
        CheckId.CONTINUOUS_TIME,
        value,
        tol,
        meaning="with the torque at each RK4 stage's own time, MuJoCo's RK4 and the "
        f"harness's reference RK4 stay on the path to {tolerances.CONTINUOUS_TIME_PER_METRE:g} "
        "m per metre of path at 1/1000 of the task's time unit (1 ms for Example 3A)",
        detail=detail,
    )


class ConvergenceStage(Stage):
    """The observed orders at timesteps near QUICK_FRACTIONS of the duration that divide
    the task's times.

    25 to 1 ms for Example 3A; `python -m validate convergence` runs all of STEP_FRACTIONS.
    The torques are the model's, like RNEA's and the simulation's.
    """

    field = "convergence"

    def run(self, evidence: Evidence) -> ConvergenceStudy:
        p = evidence.plan
        # The unit of the scenario's arm, as require_quick_study refused or accepted it.
        unit = time_unit(p.path, evidence.scenario.arm)
        dts = study_dts(p.path, p.dt, unit)
        return run(
            evidence.model, p.path, p.arm, elbow=p.elbow, dts=dts, unit=unit,
            engine=evidence.engine, ran=evidence.study_runs,
        )  # fmt: skip

    def checks(self, result: ConvergenceStudy, evidence: Evidence) -> tuple[Check, ...]:
        p = evidence.plan
        return checks_of(result, p.path, p.arm, elbow=p.elbow)
