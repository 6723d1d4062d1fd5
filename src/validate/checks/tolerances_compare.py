"""The bounds of `python -m validate compare`: how far a number of one results file may
move in another run of the same command before the move is a change.

Two float64 runs of the same computation (another MuJoCo release, another machine, another
numpy) may order their operations differently; their results then differ by round-off of
the quantity's scale, never by more. So a number's bound is its round-off floor, taken from
the scale the results file itself carries (the larger of the two files'), and fixed here
before any comparison: never fitted to the differences of the files compared. A move
beyond it is a change of the computation, however far inside the check's tolerance.
"""

from __future__ import annotations

import math

from validate.checks.check import Tolerance
from validate.checks.tolerances import (
    CROSSCHECK_ATOL,
    DYNAMICS_OPERATIONS,
    EPS,
    ROUNDOFF_STEPS_FACTOR,
    dynamics_roundoff,
)

# Counts (violations, warnings, diverged runs, misprints found) are integers: any move is
# a change.
COUNT_UNITS = ("violations", "warnings", "runs", "equations")

RELATIVE_MOVE = Tolerance(
    dynamics_roundoff(1.0),
    "relative",
    f"a relative gap (model audit) is round-off of one dynamics evaluation: at most "
    f"{DYNAMICS_OPERATIONS} operations of eps each, with the harness's "
    f"{ROUNDOFF_STEPS_FACTOR:g}-fold margin, {dynamics_roundoff(1.0):.2g}; a relative change "
    "of a parameter by 1e-9 moves it by more",
)

# Where a results file carries no round-off floor for a unit (MuJoCo Warp's float32
# checks, a unit added later), the check's tolerance stands in: every round-off tolerance
# of the harness is ROUNDOFF_STEPS_FACTOR times the round-off it admits, so round-off
# moves a value by at most this share of it.
TOLERANCE_SHARE_MOVE = Tolerance(
    1.0 / ROUNDOFF_STEPS_FACTOR,
    "of the tolerance",
    f"no round-off floor of this unit in the file: every round-off tolerance is "
    f"{ROUNDOFF_STEPS_FACTOR:g} times the round-off it admits, so round-off moves the value "
    f"by at most {1.0 / ROUNDOFF_STEPS_FACTOR:g} of the tolerance",
)


def torque_move(torque_scale: float, condition: float = 1.0) -> Tolerance:
    """The bound [N*m] of a torque or torque gap of a run whose torques reach
    `torque_scale` [N*m], solved with cond(M) up to `condition`."""
    bound = dynamics_roundoff(torque_scale, condition)
    return Tolerance(
        bound,
        "N*m",
        f"float64 round-off of one dynamics evaluation on torques up to {torque_scale:.4g} "
        f"N*m{_cond(condition)}: {ROUNDOFF_STEPS_FACTOR:g} x {DYNAMICS_OPERATIONS} "
        f"operations x eps x the scale = {bound:.3g} N*m (the round-off part of the torque "
        "checks' tolerance)",
    )


def mass_move(mass_scale: float) -> Tolerance:
    """The bound [kg*m^2] of a mass-matrix gap on entries up to `mass_scale` [kg*m^2]."""
    bound = dynamics_roundoff(mass_scale)
    return Tolerance(
        bound,
        "kg*m^2",
        f"float64 round-off of CRBA, qM and (3.14) on entries up to {mass_scale:.4g} kg*m^2: "
        f"{bound:.3g} kg*m^2 (the round-off part of the mass-matrix check's tolerance)",
    )


def floor_move(floor: float, unit: str, of: str) -> Tolerance:
    """The bound of a simulated quantity [`unit`]: the round-off `floor` its run carries
    (`of` says which: the refinement's, the study's)."""
    return Tolerance(
        floor,
        unit,
        f"the round-off floor {floor:.3g} {unit} the results carry ({of}): "
        f"{ROUNDOFF_STEPS_FACTOR:g} x steps x eps x the quantity's scale, what N steps of "
        "float64 leave in a state of that scale; an integrator's error is deterministic "
        "above it",
    )


def crosscheck_move(value: float) -> Tolerance:
    """The bound [N*m] of a cross-check gap of `value` [N*m] with no torque scale at hand
    (a sweep's row)."""
    bound = CROSSCHECK_ATOL + dynamics_roundoff(abs(value))
    return Tolerance(
        bound,
        "N*m",
        f"the cross-check's absolute bound {CROSSCHECK_ATOL:g} N*m (torques below it are not "
        "told apart from zero, so a round-off gap may move within it) plus round-off of the "
        f"gap itself, {ROUNDOFF_STEPS_FACTOR:g} x {DYNAMICS_OPERATIONS} x eps = "
        f"{ROUNDOFF_STEPS_FACTOR * DYNAMICS_OPERATIONS * EPS:.2g} of it",
    )


def _cond(condition: float) -> str:
    return f" x cond(M) {condition:.3g}" if condition != 1.0 else ""


def refinement_order_move(errors: tuple[float, float, float], floor: float) -> Tolerance:
    """The bound of a solution verification's observed order log2(d12 / d23), d the sizes
    of the differences of the runs at dt, dt/2, dt/4 whose max `errors` the file holds."""
    e1, e2, e3 = errors
    d12, d23 = abs(e1 - e2), abs(e2 - e3)  # at most the differences' sizes (triangle)
    bound = (2 * floor / d12 + 2 * floor / d23) / LN2 if min(d12, d23) > 0 else float("inf")
    return Tolerance(
        bound,
        "order",
        f"round-off moves each run by at most its floor {floor:.3g}, so each difference d by "
        f"2 x the floor: log2(d12 / d23) moves by (2 f / d12 + 2 f / d23) / ln 2 = {bound:.2g}, "
        "d12 and d23 at least the differences of the max errors the file holds",
    )


def fit_order_move(
    dts: tuple[float, ...], errors: tuple[float, ...], fitted: tuple[bool, ...], floor: float
) -> Tolerance:
    """The bound of a least-squares slope of log10(error) over log10(dt): each fitted
    error moved by at most the round-off `floor` [m]."""
    x = [math.log10(h) for h, f in zip(dts, fitted, strict=True) if f]
    e = [v for v, f in zip(errors, fitted, strict=True) if f]
    if len(x) < 2 or min(e) <= 0:
        return Tolerance(float("inf"), "order", "fewer than two fitted errors: no order")
    mean = sum(x) / len(x)
    spread = sum((xi - mean) ** 2 for xi in x)
    bound = sum(abs(xi - mean) / spread * floor / (ei * LN10) for xi, ei in zip(x, e, strict=True))
    return Tolerance(
        bound,
        "order",
        f"round-off moves each fitted error e by at most the floor {floor:.3g} m, its log10 by "
        f"floor / (e ln 10); through the least-squares weights the slope moves by {bound:.2g}",
    )


LN2, LN10 = math.log(2.0), math.log(10.0)
