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

import json
import math
import textwrap
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from validate import analytic, checks, simulate, trajectory
from validate.arrays import FloatArray
from validate.engines import mujoco_engine, mujoco_sim
from validate.errors import ValidateError
from validate.jsonable import finite, finite_fields
from validate.path import StraightLinePath
from validate.results import Environment
from validate.scenario import Arm

DTS = (0.01, 0.005, 0.0025, 0.001, 0.0005, 0.00025)
# The subset `python -m validate example3a` runs: the four largest steps cost 1700 of the
# 7700 steps per variant, and they are the only ones where the fourth-order errors stand
# above the round-off floor anyway.
QUICK_DTS = DTS[:4]
# Errors at or below this are round-off, not truncation, and are left out of the fit.
# float64 round-off in positions of 1.5 m is eps * 1.5 m = 3e-16 m a step and grows to
# about N eps * 1.5 m = 1.3e-12 m over the N = 4000 steps of 0.25 ms; the measured
# fourth-order errors stop falling there (8.9e-13 m at 1 ms, 1.1e-13 m at 0.5 ms,
# 1.4e-13 m at 0.25 ms). A point within 10x of the bound has up to 10 % round-off in it,
# which bends a fourth-order slope by more than the 0.15 the check allows.
ROUNDOFF_FLOOR_M = 1e-11
# Two points always lie on a line; a third tests that the errors follow a power law.
MIN_FIT_POINTS = 3
# The timestep at which the continuous-time runs must stay within 1e-9 m [s].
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
    """

    variant: Variant
    errors: tuple[float, ...]
    observed_order: float
    fitted: tuple[bool, ...]
    fit_residual: float
    warnings: tuple[str, ...]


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

    def to_dict(self) -> dict[str, Any]:
        return {
            "dts": list(self.dts),
            "roundoff_floor_m": self.roundoff_floor_m,
            "explanation": self.explanation,
            "runs": [
                {
                    "key": r.variant.key,
                    "label": r.variant.label,
                    "integrator": r.variant.integrator,
                    "controls": r.variant.controls,
                    "expected_order": r.variant.expected_order,
                    "observed_order": finite(r.observed_order),
                    "max_error_m": [finite(e) for e in r.errors],
                    "fitted": list(r.fitted),
                    "fit_residual_decades": finite(r.fit_residual),
                    "warnings": list(r.warnings),
                }
                for r in self.results
            ],
        }


def observed_order(
    dts: tuple[float, ...], errors: tuple[float, ...], *, floor: float = ROUNDOFF_FLOOR_M
) -> tuple[float, tuple[bool, ...], float]:
    """Least-squares slope of log(error) against log(dt), over errors above `floor`.

    Returns:
        (order, fitted, residual): the slope (NaN with fewer than MIN_FIT_POINTS usable
        points); which points entered; their largest distance from the line [decades].
    """
    e = np.asarray(errors, dtype=float)
    fitted = np.isfinite(e) & (e > floor)
    if fitted.sum() < MIN_FIT_POINTS:
        return float("nan"), tuple(bool(f) for f in fitted), float("nan")
    x, y = np.log10(np.asarray(dts)[fitted]), np.log10(e[fitted])
    slope, intercept = np.polyfit(x, y, 1)
    residual = float(np.abs(y - (slope * x + intercept)).max())
    return float(slope), tuple(bool(f) for f in fitted), residual


def run(
    model: mujoco_engine.Model,
    path: StraightLinePath,
    arm: Arm,
    *,
    elbow: str,
    dts: tuple[float, ...] = DTS,
) -> ConvergenceStudy:
    """Runs every variant at every timestep.

    Args:
        model: The compiled arm.
        path: The commanded motion.
        arm: Parameters of the torques (the model's, so only the integration is tested).
        elbow: Inverse-kinematics branch.
        dts: Timesteps [s]; those that do not divide the duration and every switch time
            are left out.

    Raises:
        ValidateError: a path the arm cannot follow.
    """
    dts = usable_dts(path, dts)
    start = trajectory.plan(path, arm, elbow=elbow, t=[0.0])
    q0, qd0 = start.theta[0], start.omega[0]
    held = [v for v in VARIANTS if v.controls != "stages"]
    errors: dict[str, list[float]] = {v.key: [] for v in VARIANTS}
    found: dict[str, list[str]] = {v.key: [] for v in VARIANTS}
    for dt in dts:
        t_grid = simulate.step_grid(path, dt)
        stages = stage_torques(path, arm, elbow=elbow, t_grid=t_grid)
        p_cmd = path.sample(t_grid).p
        held_ctrl = {"start": stages[0], "midpoint": stages[1]}
        runs = mujoco_sim.simulate_batch(
            model, q0, qd0, np.stack([held_ctrl[v.controls] for v in held]),
            dt=dt, integrators=[v.integrator for v in held],
        )  # fmt: skip
        sites = {v.key: (r.site, r.warnings) for v, r in zip(held, runs, strict=True)}
        callback = mujoco_sim.simulate_stage_torques(model, q0, qd0, *stages, dt=dt)
        sites["rk4_mjcb_control"] = (callback.site, callback.warnings)
        forward = mujoco_sim.ForwardDynamics(model)
        qpos = reference_rk4(forward, q0, qd0, *stages, dt=dt)
        sites["reference_rk4"] = (mujoco_sim.site_positions(model, qpos), forward.warnings())
        for key, (site, warnings) in sites.items():
            errors[key].append(float(np.linalg.norm(site - p_cmd, axis=1).max()))
            found[key].extend(w for w in warnings if w not in found[key])
    results = []
    for v in VARIANTS:
        order, fitted, residual = observed_order(dts, tuple(errors[v.key]))
        results.append(
            VariantResult(v, tuple(errors[v.key]), order, fitted, residual, tuple(found[v.key]))
        )
    return ConvergenceStudy(dts=tuple(dts), results=tuple(results))


def study_dts(
    path: StraightLinePath, dt: float, targets: tuple[float, ...] = QUICK_DTS
) -> tuple[float, ...]:
    """Timesteps [s] near `targets` that divide the duration and every switch time.

    The scenario's own `dt` divides them all (the step grid requires it), so in units of
    dt the times are integers N_i; every T_c / k with T_c = gcd(N_i) dt divides them too.
    Each target h becomes T_c / round(T_c / h): Example 3A keeps exactly 10, 5, 2.5 and
    1 ms, and a short or oddly timed task gets steps close to them instead of none.

    Args:
        path: The task.
        dt: The scenario's timestep [s], which divides every time of the task.
        targets: The timesteps wanted [s], largest first.
    """
    times = (path.duration, *path.switch_times)
    counts = [round(t / dt) for t in times]
    common = math.gcd(*counts) * dt
    chosen = [common / max(1, round(common / h)) for h in targets]
    return tuple(sorted(set(chosen), reverse=True))


def usable_dts(path: StraightLinePath, dts: tuple[float, ...]) -> tuple[float, ...]:
    """The timesteps [s] of `dts` that divide the path's duration and every switch time.

    A step that straddled a jump of the acceleration would cost every variant its order,
    so the others are left out of the study (and the checks say how many remain).
    """
    usable = []
    for dt in dts:
        try:
            simulate.step_grid(path, dt)
        except ValidateError:
            continue
        usable.append(dt)
    return tuple(usable)


def stage_torques(
    path: StraightLinePath, arm: Arm, *, elbow: str, t_grid: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The analytic torque at each step's start, midpoint and end, one-sided inside the step.

    Args:
        path: The commanded motion.
        arm: Parameters of (3.14)/(3.21).
        elbow: Inverse-kinematics branch.
        t_grid: Step times [s], shape (N + 1,).

    Returns:
        (start, midpoint, end) [N*m], each shape (N, 2): at t_k from the right, at
        t_k + dt/2, and at t_{k+1} from the left.
    """

    def tau(t: FloatArray, side: int) -> FloatArray:
        s = trajectory.plan(path, arm, elbow=elbow, t=t, side=side)
        return analytic.torques(s.theta, s.omega, s.alpha, arm).total

    return (
        tau(t_grid[:-1], +1),
        tau(0.5 * (t_grid[:-1] + t_grid[1:]), +1),
        tau(t_grid[1:], -1),
    )


def reference_rk4(
    forward: mujoco_sim.ForwardDynamics,
    q0: FloatArray,
    qd0: FloatArray,
    tau_start: FloatArray,
    tau_mid: FloatArray,
    tau_end: FloatArray,
    *,
    dt: float,
) -> FloatArray:
    """Classical RK4 on y = (q, qd), y' = (qd, f(q, qd, tau(t))), with exact stage torques.

    Args:
        forward: The acceleration f [rad/s^2] (MuJoCo's `mj_forward`).
        q0, qd0: Initial state [rad], [rad/s], shape (2,).
        tau_start, tau_mid, tau_end: Stage torques [N*m], shape (N, 2), as from
            :func:`stage_torques`.
        dt: Timestep [s].

    Returns:
        Joint angles at the step times [rad], shape (N + 1, 2).
    """
    h = dt
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    out = np.empty((len(tau_start) + 1, len(q)))
    out[0] = q
    for k in range(len(tau_start)):
        a1 = forward(q, qd, tau_start[k])
        v2 = qd + 0.5 * h * a1
        a2 = forward(q + 0.5 * h * qd, v2, tau_mid[k])
        v3 = qd + 0.5 * h * a2
        a3 = forward(q + 0.5 * h * v2, v3, tau_mid[k])
        v4 = qd + h * a3
        a4 = forward(q + h * v3, v4, tau_end[k])
        q = q + (h / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4)
        qd = qd + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        out[k + 1] = q
    return out


def checks_of(study: ConvergenceStudy) -> tuple[checks.Check, ...]:
    """One order check per variant, and the continuous-time runs' accuracy at 1 ms."""
    found = []
    span = f"{study.dts[0] * 1e3:g} to {study.dts[-1] * 1e3:g} ms" if study.dts else "none usable"
    for r in study.results:
        used = sum(r.fitted)
        if np.isfinite(r.observed_order):
            detail = (
                f"observed {r.observed_order:.3f}, expected {r.variant.expected_order}: fit over "
                f"{used} of {len(study.dts)} timesteps ({span}), error "
                f"{r.errors[0]:.3g} m down to {_last_fitted(r):.3g} m"
            )
        else:
            detail = (
                f"only {used} of {len(study.dts)} errors ({span}) stand above the round-off "
                f"floor {study.roundoff_floor_m:g} m: at least {MIN_FIT_POINTS} are needed"
            )
        if r.warnings:
            detail += f"; MuJoCo warned: {'; '.join(r.warnings)}"
        found.append(
            checks.convergence_order(
                r.variant.label, r.observed_order, r.variant.expected_order, detail=detail
            )
        )
    # The study's step nearest 1 ms (exactly 1 ms unless the task's switch times forbid
    # it; the fourth-order error at a step within a few per cent of 1 ms differs by less
    # than the round-off floor).
    near = min(study.dts, key=lambda h: abs(h - ACCURACY_DT))
    at_1ms = {key: study.error_at(key, near) for key in CONTINUOUS_TIME}
    where = "" if near == ACCURACY_DT else f" (at dt = {near * 1e3:.4g} ms, the study's nearest)"
    found.append(
        checks.continuous_time_accuracy(
            max(at_1ms.values()),
            detail=", ".join(
                f"{study.result(key).variant.label} {e:.3g} m" for key, e in at_1ms.items()
            )
            + where,
        )
    )
    return tuple(found)


def _last_fitted(r: VariantResult) -> float:
    return [e for e, f in zip(r.errors, r.fitted, strict=True) if f][-1]


@dataclass(frozen=True)
class StudyResults:
    """What `python -m validate convergence` found: the study, its checks, provenance.

    Attributes:
        scenario, title, elbow: The scenario studied.
        study: The errors and orders.
        checks: From :func:`checks_of`.
        environment: Versions and the model file's hash (validate.results.Environment).
    """

    scenario: str
    title: str
    elbow: str
    study: ConvergenceStudy
    checks: tuple[checks.Check, ...]
    environment: Environment

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def to_json(self) -> str:
        doc = {
            "passed": self.passed,
            "settings": {"scenario": self.scenario, "title": self.title, "elbow": self.elbow},
            "checks": [finite_fields(asdict(c)) for c in self.checks],
            "convergence": self.study.to_dict(),
            "environment": asdict(self.environment),
        }
        return json.dumps(doc, indent=1, allow_nan=False) + "\n"

    def render(self) -> str:
        """The error table, the orders and the checks, as terminal text."""
        s = self.study
        head = "".join(f"{dt * 1e3:>10g}" for dt in s.dts)
        width = max(len(r.variant.label) for r in s.results)
        lines = [
            f"Convergence study: {self.title}",
            f"model {self.environment.model_path} (sha256 {self.environment.model_sha256[:12]}), "
            f"elbow {self.elbow}",
            "",
            f"  {'max end-effector error [m] at dt [ms] =':<{width}}{head}  observed  expected",
        ]
        for r in s.results:
            cells = "".join(
                f"{e:>10.2e}" if f else f"{'(' + format(e, '.1e') + ')':>10}"
                for e, f in zip(r.errors, r.fitted, strict=True)
            )
            lines.append(
                f"  {r.variant.label:<{width}}{cells}  {r.observed_order:>8.3f}  "
                f"{r.variant.expected_order:>8d}"
            )
        lines += [
            f"  (in parentheses: at or below the round-off floor {s.roundoff_floor_m:g} m, "
            "not fitted)",
            "",
            textwrap.fill(s.explanation, width=96, initial_indent="  ", subsequent_indent="  "),
            "",
        ]
        for c in self.checks:
            verdict = "PASS" if c.passed else "FAIL"
            lines.append(
                f"  {verdict}  {c.name}: {c.value:.3g} (tolerance {c.tolerance:.3g} {c.unit})"
            )
            lines.append(f"        {c.detail}")
        failed = [c.name for c in self.checks if not c.passed]
        lines.append("")
        if failed:
            lines.append(
                f"FAIL: {len(failed)} of {len(self.checks)} checks failed: {', '.join(failed)}"
            )
        else:
            lines.append(f"PASS: all {len(self.checks)} checks passed")
        return "\n".join(lines)
