"""Solution verification: is the error of the run the integrator's, and how small a dt
would meet the tolerance?

The run is repeated at dt/2 and dt/4 (Roache's grid-convergence index, ASME V&V 20). An
integrator of order p makes an error that falls by 2^p each time dt is halved. Two
numbers follow from three runs:

* the observed order, log2(|y(dt) - y(dt/2)| / |y(dt/2) - y(dt/4)|), which must be the
  integrator's own (2 for RK4 with the torque of each step's midpoint, 1 for Euler);
* the Richardson extrapolation y* = y(dt/4) + (y(dt/4) - y(dt/2)) / (2^p - 1), the run
  as it would be at dt -> 0. Its distance from the book's path must be small against the
  error at dt: an error that is discretization vanishes there, an error of the model's
  physics (damping, a wrong mass) stays whole.

The same is done for the energy balance's residual, which RK4 with held torques makes
fourth order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Check, Tolerance, make_check

# The order of the error of each integrator with the torque held at each step's midpoint
# (tracking), and of the energy balance's residual with held torques.
TRACKING_ORDER = {"rk4": 2, "euler": 1, "implicitfast": 1}
ENERGY_ORDER = {"rk4": 4, "euler": 1, "implicitfast": 1}


@dataclass(frozen=True)
class Refinement:
    """One quantity at dt, dt/2 and dt/4, compared on the coarse grid.

    Attributes:
        quantity: What was refined, e.g. "end-effector error".
        unit: Its unit.
        dts: The three timesteps [s], largest first.
        errors: Its largest magnitude in each run, in `unit`.
        expected_order: The integrator's order for it.
        observed_order: From the three runs; NaN when their differences are at round-off.
        extrapolated: The largest magnitude of its Richardson extrapolation to dt -> 0.
        floor: The round-off floor, in `unit`, below which differences are noise.
        differences: The largest difference between the runs at dt and dt/2, and at dt/2
            and dt/4, in `unit`: the order is observed only when both exceed `floor`.
        amplified_floor: The floor as the open-loop task grows it
            (:func:`validate.checks.tolerances.open_loop_floor`), when that is what the
            runs are judged against (the tracking error on float64); None: `floor` itself.
    """

    quantity: str
    unit: str
    dts: tuple[float, float, float]
    errors: tuple[float, float, float]
    expected_order: int
    observed_order: float
    extrapolated: float
    floor: float
    differences: tuple[float, float]
    amplified_floor: float | None = None

    @property
    def judged_floor(self) -> float:
        """The floor the runs are judged against: the amplified one where there is one."""
        return self.floor if self.amplified_floor is None else self.amplified_floor

    @property
    def at_roundoff(self) -> bool:
        """Whether the runs differ by no more than round-off (no order to observe).

        Not when a run's values are non-finite (a diverged run): then the order is NaN
        because there is nothing to measure, and its check fails.
        """
        finite = all(math.isfinite(e) for e in self.errors)
        return finite and not math.isfinite(self.observed_order)

    def dt_for(self, tolerance: float) -> float:
        """The timestep [s] at which the error would fall to `tolerance`, by the order."""
        order = self.observed_order if self.observed_order > 0.5 else self.expected_order
        return self.dts[0] * (tolerance / self.errors[0]) ** (1.0 / order)


def stops_shrinking(coarse: tuple[float, float], fine: tuple[float, float], *, order: int) -> bool:
    """Whether an error stops shrinking from one timestep to a finer one, as an error at
    the precision's floor does and an error of order p does not.

    From h_c to h_f an error of order p shrinks by (h_c / h_f)^p, one at the floor not at
    all; the rule splits the two halfway on the log scale: the local order is below p/2.
    For one halving that is a shrink by less than 2^(p/2): 2 at second order (the error at
    dt/2 more than half the error at dt), sqrt(2) at first. Fixed by the order alone.

    Args:
        coarse: (h_c [s], its error). fine: (h_f [s], its error), h_f < h_c.
        order: The integrator's order p.
    """
    (h_c, e_c), (h_f, e_f) = coarse, fine
    if not (math.isfinite(e_c) and math.isfinite(e_f)) or e_c <= 0:
        return False
    return e_f > e_c * (h_f / h_c) ** (order / 2)


def refine(
    runs: tuple[FloatArray, FloatArray, FloatArray],
    *,
    quantity: str,
    unit: str,
    dts: tuple[float, float, float],
    expected_order: int,
    floor: float,
    amplified_floor: float | None = None,
) -> Refinement:
    """The observed order and the extrapolation of an error sampled at dt, dt/2, dt/4.

    Args:
        runs: The error (e.g. simulated minus commanded position) of each run on the
            coarse grid, shape (n,) or (n, d); a row's magnitude is its norm.
        quantity, unit: For people.
        dts: The timesteps [s], largest first, each half the one before.
        expected_order: The integrator's order p, used for the extrapolation.
        floor: Differences at or below it are round-off [unit].
        amplified_floor: The floor grown by the open-loop task, which then takes its
            place in the judgement (None: `floor` alone).
    """
    e1, e2, e3 = (np.asarray(r, dtype=float) for r in runs)

    def size(x: FloatArray) -> float:
        return float(np.max(np.linalg.norm(x.reshape(len(x), -1), axis=1)))

    d12, d23 = size(e1 - e2), size(e2 - e3)
    judged = floor if amplified_floor is None else amplified_floor
    observed = math.log2(d12 / d23) if min(d12, d23) > judged else math.nan
    extrapolated = e3 + (e3 - e2) / (2.0**expected_order - 1.0)
    return Refinement(
        quantity=quantity,
        unit=unit,
        dts=dts,
        errors=(size(e1), size(e2), size(e3)),
        expected_order=expected_order,
        observed_order=observed,
        extrapolated=size(extrapolated),
        floor=floor,
        differences=(d12, d23),
        amplified_floor=amplified_floor,
    )


def order_check(name: str, r: Refinement) -> Check:
    """The observed order of `r` against the integrator's."""
    span = f"dt = {r.dts[0]:g}, {r.dts[1]:g}, {r.dts[2]:g} s"
    if r.at_roundoff:
        value = 0.0
        detail = _at_roundoff(r, span)
    else:
        value = abs(r.observed_order - r.expected_order)
        detail = (
            f"observed {r.observed_order:.3f}, expected {r.expected_order} ({span}; "
            f"{r.quantity} {r.errors[0]:.3g}, {r.errors[1]:.3g}, {r.errors[2]:.3g} {r.unit})"
        )
        if not all(math.isfinite(e) for e in r.errors):
            detail += "; a run holds non-finite values (see simulation: stable)"
        elif value > tolerances.ORDER.value:
            detail += (
                "; the error does not shrink at the integrator's rate: dt is outside the "
                "asymptotic range, or the controls are not what the integrator expects"
            )
    return make_check(
        name,
        value,
        tolerances.ORDER,
        meaning=f"the {r.quantity} shrinks at the integrator's order as dt is halved",
        detail=detail,
    )


def _at_roundoff(r: Refinement, span: str) -> str:
    """Which runs differ by no more than the floor: all three, or one pair of them (one
    pair within it is enough to leave no order to observe)."""
    (d12, d23), unit = r.differences, r.unit
    floor = f"the round-off floor {r.judged_floor:.3g} {unit}{_grown(r)}"
    if max(d12, d23) <= r.judged_floor:
        return (
            f"the three runs ({span}) differ by no more than {floor}: nothing is left to converge"
        )
    if d23 <= r.judged_floor:
        pairs = f"dt/2 and dt/4 differ by {d23:.3g} {unit}, those at dt and dt/2 by {d12:.3g}"
    else:
        pairs = f"dt and dt/2 differ by {d12:.3g} {unit}, those at dt/2 and dt/4 by {d23:.3g}"
    return (
        f"the runs ({span}) at {pairs} {unit}: one pair within {floor} leaves no order to observe"
    )


def vanishes_check(
    name: str, r: Refinement, *, reference: str = "the book's", allowance: float = 0.0
) -> Check:
    """What is left of `r` when the runs are extrapolated to dt -> 0; `reference` is whose
    dynamics gave the torques (a robot's: "the URDF's"), named when the error remains.

    Args:
        allowance: What two files the cross-check judged alike within their written
            precision make of this quantity [r.unit], computed from both (0: one model):
            it may remain too, as their difference, not the integrator's.
    """
    tol = tolerances.extrapolation_tolerance(r.errors[0], r.judged_floor, r.unit)
    if allowance > 0.0:
        tol = Tolerance(
            tol.value + allowance,
            tol.unit,
            f"{tol.reason}; plus {allowance:.3g} {tol.unit}, what the simulated file and the "
            "URDF, alike within their written precision (the parity), make of it apart",
        )
    share = r.extrapolated / r.errors[0] if r.errors[0] > 0 else 0.0
    detail = (
        f"extrapolated to dt -> 0 the {r.quantity} is {r.extrapolated:.3g} {r.unit}, "
        f"{share:.2%} of its {r.errors[0]:.3g} {r.unit} at dt = {r.dts[0]:g} s"
    )
    if allowance > 0.0:
        detail += f"; {allowance:.3g} {r.unit} of what may remain is the two files' difference"
    if r.extrapolated > tol.value:
        # Above the floor the task's open loop grows round-off to (at most): not round-off.
        detail += (
            f": the {r.quantity} does not vanish as dt -> 0, so it is not the integrator's; "
            f"the model's physics differs from {reference}"
        )
    return make_check(
        name,
        r.extrapolated,
        tol,
        meaning=f"the {r.quantity} is the integrator's alone: it vanishes as dt -> 0",
        detail=detail,
    )


def _grown(r: Refinement) -> str:
    """How the floor of `r` was grown by the open-loop task, for a detail ('' if not)."""
    if r.amplified_floor is None or r.floor <= 0:
        return ""
    return " (float64's 10 N eps X on the path and the arm's reach, grown by the open loop)"
