"""The convergence study's records: the timesteps, the variants and what theory expects of
each, their errors and observed orders (:mod:`validate.checks.convergence` runs and judges
them; the report and the JSON read these).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.engines.runs import Divergence

# The study's timesteps are fractions of the task's time unit, its duration T unless
# gravity makes it slow (time_unit below) [s per s]: the commanded motion is a function of
# t/T, and an integrator of order p leaves about L (dt/T)^p on a path of length L, so steps
# at the same dt/T put the errors of a move of any duration, length or speed at the same
# share of the path (a 10 s move of 100 m at 10 to 1 ms had one fourth-order error above
# the floor; at 250 to 10 ms it has Example 3A's five). Example 3A lasts T = 1 s, so these
# are its steps in seconds, as before.
# 1/40 and 1/50 of T are there for the fourth-order runs, whose errors reach the round-off
# floor by T/1000 (their fits had 3 points, T/100 to T/400). On Example 3A the local order
# between neighbouring steps is 3.94 to 3.99 from 25 ms down, 3.90 from 50 ms (left out);
# 40 ms does not divide 0.5 s. The lower orders are not fitted there: past their asymptotic
# range (0.6 m on the long diagonal at T/40), those steps bent its Euler fit by 0.09.
COARSE_FRACTIONS = (0.025, 0.02)
STEP_FRACTIONS = (*COARSE_FRACTIONS, 0.01, 0.005, 0.0025, 0.001, 0.0005, 0.00025)
# The subset `python -m validate example3a` and `run` take: the six largest fractions cost
# 1790 of the 7790 steps per variant; the fourth-order errors stand above the round-off
# floor only at the five coarsest, and T/1000 is the continuous-time accuracy check's.
QUICK_FRACTIONS = STEP_FRACTIONS[:6]
# Errors at or below the round-off floor are round-off, not truncation, and are left out
# of the fit. float64 round-off in positions of size X is eps X a step and grows to about
# N eps X over N steps; the study's floor is roundoff_floor(X, N) = 10 N eps X with X the
# path's largest coordinate and N the steps of its finest run (study_floor), which bounds
# every run of the study. On Example 3A (X = 1.5 m) that is 3.3e-12 m for the quick study
# (N = 1000) and 1.3e-11 m for the full one (N = 4000); the measured fourth-order errors
# stop falling there (8.9e-13 m at 1 ms, 1.1e-13 m at 0.5 ms, 1.4e-13 m at 0.25 ms), and
# 2.5 ms, 3.99e-11 m, stands above both. The factor 10: a point within 10x of N eps X may
# carry up to 10 % round-off, which bends a fourth-order slope by more than the 0.15 the
# check allows. The steps per run are the same at every T (T / dt is fixed), so the floor
# scales with the coordinates alone, as the errors do.
# The same dt/T gives the same errors only at the same sqrt(g / l) T, l = l1 + l2 the
# reach: driven open loop, an error grows under gravity at a rate of order sqrt(g / l), by
# up to exp(sqrt(g / l) T) over the move (the long diagonal at T = 2 s gives, at every
# dt/T, the errors it gives at T = 1 s with g = 39.2 m/s^2; with g = 0.01 m/s^2 its Euler
# errors are a quarter as large and its fit 1.025). The fractions and the asymptotic ranges
# above were set on the book's move, sqrt(9.8 / 2) x 1 s = 2.21; a slower task (the long
# diagonal: 4.43, Euler errors of 14 % of its path at T/100 = 20 ms, fit 0.84) is judged
# at the same shares of the time in which it would have the book's 2.21, the duration of
# the book-like move of its arm (1 s for the shipped 1 m arms, 10 s for 100 m links).
BOOK_GRAVITY_TIMES = math.sqrt(9.8 / 2.0)
# Two points always lie on a line, a third tests that the errors follow a power law; a
# fourth keeps one point with more round-off or higher-order share from setting the slope.
MIN_FIT_POINTS = 4
# A task must allow MIN_FIT_POINTS steps at least this coarse [share of the unit] for the
# fourth-order fits, or the study is refused before it runs: finer ones fall within a few
# times of the round-off floor (on Example 3A, C (dt/T)^4 with C = 1.0 m is 3.9e-11 m at
# T/400 and 7.7e-12 m at T/600, about twice the quick study's floor); at another T the
# errors at the same dt/T are the same share of the path.
FOURTH_ORDER_FINEST_FRACTION = 0.0025
# The most a study step may be of the task's shortest smooth piece (between its start,
# switch times and end; plan.shortest_piece), for every order: the fourth-order error's
# next term is a share of order h / tau of the leading one on a piece of duration tau, so
# the asymptotic range is a number of steps per piece, not a share of the duration. 20 is
# the book's move's, where the fractions and their asymptotic range were set: its coarsest
# step, 25 ms, is 1/20 of its 0.5 s halves (local order 3.94; at 1/10, 50 ms, 3.90, left
# out). A shorter piece (a 0.25 s ramp) gets finer coarse steps (12.5 ms), so that each
# smooth piece is resolved as the book's are; a piece at least 20 x 25 ms is not capped.
STEPS_PER_PIECE = 20
# The least ratio of the coarsest fourth-order step to the finest one
# (FOURTH_ORDER_FINEST_FRACTION of the unit): a fitted error above the floor carries at
# most 10 % round-off, log10(1.1) = 0.041 decades, which bends a least-squares slope over
# s decades of dt by at most 2 x 0.041 / s; over log10(4) = 0.6 decades that is 0.137,
# inside the check's 0.15. A task whose shortest piece leaves a narrower window (a piece
# shorter than 20 x 4 x 2.5 ms = 0.2 s on a 1 s unit) is refused before it runs.
FOURTH_ORDER_SPAN = 4.0
# The timestep [share of the unit] at which the continuous-time runs must stay within 1e-9 m per
# metre of path: 1 ms on Example 3A (tolerances.continuous_time_tolerance).
ACCURACY_FRACTION = 0.001
_HELD_AT_START = (
    "Held at the step's start, the torque is off from its average over the step by "
    "τ′·Δt/2, an O(Δt) error in every step's impulse that always has the same sign, so the "
    "path error is O(Δt) whatever the integrator: RK4 falls from its fourth order to the "
    "first, one order below the midpoint hold, where the first-order term cancels and "
    "O(Δt²) is left."
)
EXPLANATION = (
    f"{_HELD_AT_START} Only a torque evaluated at each RK4 stage's own time (the two "
    "continuous-time runs) lets RK4 keep its fourth order."
)
# A study on MuJoCo Warp has the held variants alone (NOT_RUN_REASON): no continuous-time
# runs to point at.
WARP_EXPLANATION = (
    f"{_HELD_AT_START} Only a torque evaluated at each RK4 stage's own time lets RK4 keep "
    "its fourth order, and only MuJoCo C's study runs it (--engine mujoco)."
)

# Why the stage-torque variants are not in a study on MuJoCo Warp (checks/study_warp.py).
NOT_RUN_REASON = (
    "not run on MuJoCo Warp: the torque of each RK4 stage's own time needs MuJoCo C's "
    "mjcb_control callback (or, for the reference RK4, MuJoCo C's mj_forward); Warp holds "
    "each step's control over the step, so the continuous-time accuracy check is not made"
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
        floor_from_dt: On MuJoCo Warp, the largest timestep [s] from which every finer
            run's error is at its float32 floor (where the error stops shrinking), or None.
    """

    variant: Variant
    errors: tuple[float, ...]
    observed_order: float
    fitted: tuple[bool, ...]
    fit_residual: float
    warnings: tuple[str, ...]
    divergences: tuple[Divergence | None, ...] = ()
    floor_from_dt: float | None = None


@dataclass(frozen=True)
class ConvergenceStudy:
    """Every variant at every timestep.

    Attributes:
        dts: Timesteps [s], largest first.
        results: One per variant, in VARIANTS order.
        roundoff_floor_m: Errors at or below it were left out of the fits [m]
            (:func:`validate.checks.convergence.study_floor`).
        unit_s: The task's time unit [s], of which the steps are shares (its duration,
            unless gravity makes it slow: :func:`validate.checks.convergence.time_unit`).
        explanation: Why holding the torque at the step's start costs RK4 its order.
        engine: "mujoco" (MuJoCo C, float64) or "warp" (MuJoCo Warp, float32).
        fit_floors_m: On Warp, each run's float32 floor [m], per timestep
            (:func:`validate.checks.tolerances_float32.float32_fit_floor`); `roundoff_floor_m` is
            then the largest of them.
        not_run: On Warp, the variants that cannot run there, as (key, label).
        not_run_reason: Why (NOT_RUN_REASON), or "" when every variant ran.
    """

    dts: tuple[float, ...]
    results: tuple[VariantResult, ...]
    roundoff_floor_m: float
    unit_s: float
    explanation: str = EXPLANATION
    engine: str = "mujoco"
    fit_floors_m: tuple[float, ...] = ()
    not_run: tuple[tuple[str, str], ...] = ()
    not_run_reason: str = ""

    @property
    def accuracy_dt(self) -> float:
        """The study's step [s] nearest ACCURACY_FRACTION of the unit, 1/1000 of it: exactly
        it unless the task's switch times forbid it (the continuous-time check's)."""
        target = self.unit_s * ACCURACY_FRACTION
        return min(self.dts, key=lambda h: abs(h - target))

    def result(self, key: str) -> VariantResult:
        return next(r for r in self.results if r.variant.key == key)

    def error_at(self, key: str, dt: float) -> float:
        """The max error [m] of variant `key` at timestep `dt`."""
        return self.result(key).errors[self.dts.index(dt)]

    def has(self, key: str) -> bool:
        """Whether variant `key` ran (on Warp the stage-torque variants do not)."""
        return any(r.variant.key == key for r in self.results)

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`validate.results.jsonable`); MuJoCo C's keys are
        those of every study, Warp's add its engine, floors and the variants not run."""
        found = {
            "dts": self.dts,
            "unit_s": self.unit_s,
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
                    **({"floor_from_dt_s": r.floor_from_dt} if self.fit_floors_m else {}),
                }
                for r in self.results
            ],
        }
        if self.fit_floors_m:  # fitted above each run's float32 floor (MuJoCo Warp's study)
            found |= {
                "engine": self.engine,
                "fit_floors_m": self.fit_floors_m,
                "not_run": [{"key": k, "label": label} for k, label in self.not_run],
                "not_run_reason": self.not_run_reason,
            }
        return found


def observed_order(
    dts: tuple[float, ...],
    errors: tuple[float, ...],
    *,
    floor: float,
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
