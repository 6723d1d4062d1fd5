"""Convergence study: the observed order of accuracy of each way of simulating the path.

The commanded path is a manufactured solution: the exact motion is known, so the error
of a run is measured, not guessed. Each variant runs at every timestep of DTS (each
divides the switch time 0.5 s, so no step straddles the jump of the acceleration); its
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

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.arm.params import Arm
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, Tolerance, convergence_order_id, make_check
from validate.checks.stage import Evidence, Stage
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim
from validate.engines.runs import Divergence
from validate.task import plan, trajectory
from validate.task.path import StraightLinePath

# 25 and 20 ms are there for the fourth-order runs, whose errors reach the round-off floor
# by 1 ms (their fits had 3 points, 10 to 2.5 ms). On Example 3A the local order between
# neighbouring steps is 3.94 to 3.99 from 25 ms down, 3.90 from 50 ms (left out); 40 ms does
# not divide 0.5 s. The lower orders are not fitted there: past their asymptotic range
# (0.6 m on the long diagonal at 25 ms), those steps bent its Euler fit by 0.09.
COARSE_DTS = (0.025, 0.02)
DTS = (*COARSE_DTS, 0.01, 0.005, 0.0025, 0.001, 0.0005, 0.00025)
# The subset `python -m validate example3a` runs: the six largest steps cost 1790 of the
# 7790 steps per variant; the fourth-order errors stand above the round-off floor only at
# the five coarsest, and 1 ms is the continuous-time accuracy check's.
QUICK_DTS = DTS[:6]
# Errors at or below this are round-off, not truncation, and are left out of the fit.
# float64 round-off in positions of 1.5 m is eps * 1.5 m = 3e-16 m a step and grows to
# about N eps * 1.5 m = 1.3e-12 m over the N = 4000 steps of 0.25 ms; the measured
# fourth-order errors stop falling there (8.9e-13 m at 1 ms, 1.1e-13 m at 0.5 ms,
# 1.4e-13 m at 0.25 ms). A point within 10x of the bound has up to 10 % round-off in it,
# which bends a fourth-order slope by more than the 0.15 the check allows.
ROUNDOFF_FLOOR_M = 1e-11
# Two points always lie on a line, a third tests that the errors follow a power law; a
# fourth keeps one point with more round-off or higher-order share from setting the slope.
MIN_FIT_POINTS = 4
# A task must allow MIN_FIT_POINTS steps at least this coarse [s] for the fourth-order fits,
# or the study is refused before it runs: finer ones fall within a few times of the
# round-off floor at the problem's own scale (on Example 3A, C dt^4 with C = 1.0 m/s^4 is
# 3.9e-11 m at 2.5 ms and 7.7e-12 m, below the floor, at 1.67 ms).
FOURTH_ORDER_FINEST_DT = 0.0025
# The timestep at which the continuous-time runs must stay within 1e-9 m per metre [s].
ACCURACY_DT = 0.001
EXPLANATION = (
    "Held at the step's start, the torque is off from its average over the step by "
    "τ′·Δt/2, an O(Δt) error in every step's impulse that always has the same sign, so the "
    "path error is O(Δt) whatever the integrator: RK4 falls from its fourth order to the "
    "first, one order below the midpoint hold, where the first-order term cancels and "
    "O(Δt²) is left. Only a torque evaluated at each RK4 stage's own time (the two "
    "continuous-time runs) lets RK4 keep its fourth order."
)


@dataclass(frozen=True)
class Variant:
    """One way of simulating the commanded motion.

    Attributes:
        key: Stable identifier (JSON, check names).
        label: For people.
        integrator: MuJoCo integrator, or "reference" for the harness's own RK4.
        controls: "start" or "midpoint" (held over the step) or "stages" (each stage's own).
        expected_order: What theory gives.
    """

    key: str
    label: str
    integrator: str
    controls: str
    expected_order: int


VARIANTS = (
    Variant("euler", "MuJoCo Euler, held at midpoints", "euler", "midpoint", 1),
    Variant(
        "implicitfast", "MuJoCo implicitfast, held at midpoints", "implicitfast", "midpoint", 1
    ),
    Variant("rk4_start", "MuJoCo RK4, held at step starts", "rk4", "start", 1),
    Variant("rk4_midpoint", "MuJoCo RK4, held at midpoints", "rk4", "midpoint", 2),
    Variant("rk4_mjcb_control", "MuJoCo RK4, stage torques by mjcb_control", "rk4", "stages", 4),
    Variant(
        "reference_rk4", "harness RK4 over mj_forward, stage torques", "reference", "stages", 4
    ),
)
CONTINUOUS_TIME = tuple(v.key for v in VARIANTS if v.controls == "stages")


@dataclass(frozen=True)
class VariantResult:
    """One variant's errors over the timesteps and its observed order.

    Attributes:
        variant: What was run.
        errors: Max end-effector error [m] per timestep of the study, in its order.
        observed_order: Least-squares slope of log(error) vs log(dt) over `fitted`; NaN
            when fewer than MIN_FIT_POINTS errors stand above the round-off floor.
        fitted: Per timestep, whether its error entered the fit.
        fit_residual: Largest distance of a fitted point from the line, in decades.
        warnings: MuJoCo warnings raised during the runs.
        divergences: Per timestep, where its run diverged or MuJoCo reset it (its error
            is then NaN), or None.
    """

    variant: Variant
    errors: tuple[float, ...]
    observed_order: float
    fitted: tuple[bool, ...]
    fit_residual: float
    warnings: tuple[str, ...]
    divergences: tuple[Divergence | None, ...] = ()


@dataclass(frozen=True)
class ConvergenceStudy:
    """Every variant at every timestep.

    Attributes:
        dts: Timesteps [s], largest first.
        results: One per variant, in VARIANTS order.
        roundoff_floor_m: Errors at or below it were left out of the fits [m].
        explanation: Why holding the torque at the step's start costs RK4 its order.
    """

    dts: tuple[float, ...]
    results: tuple[VariantResult, ...]
    roundoff_floor_m: float = ROUNDOFF_FLOOR_M
    explanation: str = EXPLANATION

    def result(self, key: str) -> VariantResult:
        return next(r for r in self.results if r.variant.key == key)

    def error_at(self, key: str, dt: float) -> float:
        """The max error [m] of variant `key` at timestep `dt`."""
        return self.result(key).errors[self.dts.index(dt)]

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`validate.results.jsonable`)."""
        return {
            "dts": self.dts,
            "roundoff_floor_m": self.roundoff_floor_m,
            "explanation": self.explanation,
            "runs": [
                {
                    "key": r.variant.key,
                    "label": r.variant.label,
                    "integrator": r.variant.integrator,
                    "controls": r.variant.controls,
                    "expected_order": r.variant.expected_order,
                    "observed_order": r.observed_order,
                    "max_error_m": r.errors,
                    "fitted": r.fitted,
                    "fit_residual_decades": r.fit_residual,
                    "warnings": r.warnings,
                    "divergences": r.divergences,
                }
                for r in self.results
            ],
        }


def observed_order(
    dts: tuple[float, ...],
    errors: tuple[float, ...],
    *,
    floor: float = ROUNDOFF_FLOOR_M,
    use: tuple[bool, ...] | None = None,
) -> tuple[float, tuple[bool, ...], float]:
    """Least-squares slope of log(error) against log(dt), over errors above `floor`.

    Args:
        dts: Timesteps [s]. errors: The max error [m] at each.
        floor: Errors at or below it are round-off and left out [m].
        use: Per timestep, whether it may enter the fit at all (None: every one).

    Returns:
        (order, fitted, residual): the slope (NaN with fewer than MIN_FIT_POINTS usable
        points); which points entered; their largest distance from the line [decades].
    """
    e = np.asarray(errors, dtype=float)
    fitted = np.isfinite(e) & (e > floor)
    if use is not None:
        fitted &= np.asarray(use, dtype=bool)
    if fitted.sum() < MIN_FIT_POINTS:
        return float("nan"), tuple(bool(f) for f in fitted), float("nan")
    x, y = np.log10(np.asarray(dts)[fitted]), np.log10(e[fitted])
    slope, intercept = np.polyfit(x, y, 1)
    residual = float(np.abs(y - (slope * x + intercept)).max())
    return float(slope), tuple(bool(f) for f in fitted), residual


def run(
    model: mujoco_model.Model,
    path: StraightLinePath,
    arm: Arm,
    *,
    elbow: str,
    dts: tuple[float, ...] = DTS,
    coarse: int = len(COARSE_DTS),
) -> ConvergenceStudy:
    """Runs every variant at every timestep.

    Args:
        model: The compiled arm.
        path: The commanded motion.
        arm: Parameters of the torques (the model's, so only the integration is tested).
        elbow: Inverse-kinematics branch.
        dts: Timesteps [s], largest first; those that do not divide the duration and every
            switch time are left out.
        coarse: How many of the first `dts` enter the fourth-order fits only.

    Raises:
        ValidateError: a path the arm cannot follow, or too few usable steps to fit
            (:func:`require_fit`).
    """
    dts, coarse_steps = require_fit(path, dts, coarse=coarse)
    start = trajectory.sample(path, arm, elbow=elbow, t=[0.0])
    q0, qd0 = start.theta[0], start.omega[0]
    held = [v for v in VARIANTS if v.controls != "stages"]
    errors: dict[str, list[float]] = {v.key: [] for v in VARIANTS}
    found: dict[str, list[str]] = {v.key: [] for v in VARIANTS}
    diverged: dict[str, list[Divergence | None]] = {v.key: [] for v in VARIANTS}
    for dt in dts:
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
        sites["reference_rk4"] = mujoco_sim.reference_rollout(model, q0, qd0, *stages, dt=dt)
        for key, r in sites.items():
            # A diverged run holds NaN from its divergence on: its error is NaN.
            errors[key].append(float(np.linalg.norm(r.site - p_cmd, axis=1).max()))
            found[key].extend(w for w in r.warnings if w not in found[key])
            diverged[key].append(r.divergence)
    results = []
    for v in VARIANTS:
        use = tuple(v.expected_order >= 4 or not c for c in coarse_steps)
        order, fitted, residual = observed_order(dts, tuple(errors[v.key]), use=use)
        runs_of_v = (tuple(errors[v.key]), order, fitted, residual, tuple(found[v.key]))
        results.append(VariantResult(v, *runs_of_v, divergences=tuple(diverged[v.key])))
    return ConvergenceStudy(dts=tuple(dts), results=tuple(results))


def study_dts(
    path: StraightLinePath, dt: float, targets: tuple[float, ...] = QUICK_DTS
) -> tuple[float, ...]:
    """Distinct timesteps [s] near `targets` that divide every time of the task, one per
    target (:func:`validate.task.plan.study_steps`): exactly QUICK_DTS for Example 3A."""
    return plan.study_steps(path, dt, targets)


def usable_dts(path: StraightLinePath, dts: tuple[float, ...]) -> tuple[float, ...]:
    """The timesteps [s] of `dts` that divide the path's duration and every switch time."""
    return plan.dividing(path, dts)


def require_fit(
    path: StraightLinePath, dts: tuple[float, ...], *, coarse: int = len(COARSE_DTS)
) -> tuple[tuple[float, ...], tuple[bool, ...]]:
    """The usable steps of `dts` [s] and which of them are coarse (fitted for fourth order
    only), refused before anything runs when too few to fit.

    Each order is a fit over at least MIN_FIT_POINTS errors above the round-off floor. The
    fourth-order runs approach the floor below FOURTH_ORDER_FINEST_DT, so their fits need
    MIN_FIT_POINTS usable steps at least that coarse; the lower orders are fitted on the
    steps after the first `coarse`, and need MIN_FIT_POINTS of those. A study without them
    could only fail its order checks as NaN: that is bad input (the task's times allow too
    few steps), not a failed check.

    Raises:
        ValidateError: naming the steps the task allows and what to change.
    """
    return plan.require_steps(
        path, dts, coarse=coarse, points=MIN_FIT_POINTS,
        finest=FOURTH_ORDER_FINEST_DT, grid=QUICK_DTS,
    )  # fmt: skip


def require_quick_study(path: StraightLinePath, dt: float) -> None:
    """Refuses, before anything runs, a task whose quick study (a run's depth stage, at
    :func:`study_dts`) has too few steps to fit; see :func:`require_fit`."""
    require_fit(path, study_dts(path, dt), coarse=len(COARSE_DTS))


def checks_of(study: ConvergenceStudy, path: StraightLinePath) -> tuple[Check, ...]:
    """One order check per variant, and the continuous-time runs' accuracy at 1 ms.

    Args:
        study: From :func:`run`.
        path: The task it ran (its length and coordinates scale the 1 ms bound).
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
    # The study's step nearest 1 ms (exactly 1 ms unless the task's switch times forbid
    # it; the fourth-order error at a step within a few per cent of 1 ms differs by less
    # than the round-off floor).
    near = min(study.dts, key=lambda h: abs(h - ACCURACY_DT))
    at_1ms = {key: study.error_at(key, near) for key in CONTINUOUS_TIME}
    where = "" if near == ACCURACY_DT else f" (at dt = {near * 1e3:.4g} ms, the study's nearest)"
    scale = float(np.abs(np.stack([path.start, path.end])).max())
    tol = tolerances.continuous_time_tolerance(path.length, scale, round(path.duration / near))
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
    """Both continuous-time runs at dt = 1 ms: their larger error [m] against `tol`."""
    return make_check(
        CheckId.CONTINUOUS_TIME,
        value,
        tol,
        meaning="with the torque at each RK4 stage's own time, MuJoCo's RK4 and the "
        f"harness's reference RK4 stay on the path to {tolerances.CONTINUOUS_TIME_PER_METRE:g} "
        "m per metre of path at dt = 1 ms",
        detail=detail,
    )


class ConvergenceStage(Stage):
    """The observed orders at timesteps near QUICK_DTS that divide the task's times.

    Exactly QUICK_DTS for Example 3A; `python -m validate convergence` runs all of DTS.
    The torques are the model's, like RNEA's and the simulation's.
    """

    field = "convergence"

    def run(self, evidence: Evidence) -> ConvergenceStudy:
        p = evidence.plan
        return run(evidence.model, p.path, p.arm, elbow=p.elbow, dts=study_dts(p.path, p.dt))

    def checks(self, result: ConvergenceStudy, evidence: Evidence) -> tuple[Check, ...]:
        return checks_of(result, evidence.plan.path)
