"""The precision-dependent bounds, chosen by what the engine reports about itself.

An engine (:class:`validate.engines.engine.Engine`) says whether its states are float32
(MuJoCo Warp) or float64 (MuJoCo C); the round-off floors and the bounds on what it
computes follow from that alone: float64's from :mod:`validate.checks.tolerances`,
float32's from :mod:`validate.checks.tolerances_float32` (float64's with float32's unit
round-off 2^-24). No check compares an engine's name.
"""

from __future__ import annotations

import math
from typing import Protocol

from validate.checks import tolerances, tolerances_float32, verification
from validate.checks.check import Tolerance
from validate.checks.verification import Refinement


class Precise(Protocol):
    """What the bounds read of an engine (an Engine, or a run's evidence)."""

    @property
    def float32(self) -> bool: ...


def torque_tolerance(engine: Precise, scale: float) -> Tolerance:
    """The bound [N*m] on the engine's inverse dynamics against float64 torques whose
    parts reach `scale`: float64's, or float32's on a float32 engine."""
    if engine.float32:
        return tolerances_float32.float32_torque_tolerance(scale)
    return tolerances.torque_tolerance(scale)


def state_floor(engine: Precise, scale: float, steps: int) -> float:
    """Below this the runs of `steps` steps of a quantity of size `scale` differ by the
    engine's round-off (its unit): float64's 10 N eps X, or float32's sqrt(N) u X."""
    if engine.float32:
        return tolerances_float32.float32_state_floor(scale, steps)
    return tolerances.roundoff_floor(scale, steps)


def verification_floor(scale: float, steps: int) -> float:
    """float32's floor of a verification whose reruns reached it, 10 sqrt(N) u X: within
    it no order is observable (only a float32 engine's reruns reach a floor)."""
    return tolerances_float32.float32_verification_floor(scale, steps)


def floor_reached(engine: Precise, r: Refinement, *, scale: float, steps: int) -> float | None:
    """The error a float32 engine's reruns stop at (:func:`float32_floor`); None on a
    float64 engine, whose reruns of an order that is off would look the same."""
    return float32_floor(r, scale=scale, steps=steps) if engine.float32 else None


def float32_floor(r: Refinement, *, scale: float, steps: int) -> float | None:
    """The error [m] a float32 engine stops at, when the reruns show it; else None.

    Found from the runs, not assumed: from dt/2 to dt/4 the error stops shrinking at the
    integrator's order (:func:`validate.checks.verification.stops_shrinking`), and it is
    within what the harness attributes to float32: :func:`verification_floor` of the
    position scale `scale` and the finest rerun's `steps`. The floor is the larger of the
    two finer runs' errors (the smaller may be a lucky dip, which a tolerance set to it
    would not reliably meet again), but never more than the run's own error at dt.
    """
    e = r.errors
    if not all(math.isfinite(x) for x in e):
        return None  # a diverged run is the stability check's, not a floor
    if not verification.stops_shrinking((r.dts[1], e[1]), (r.dts[2], e[2]), order=r.expected_order):
        return None
    floor = max(e[1], e[2])
    return min(floor, e[0]) if floor <= verification_floor(scale, steps) else None
