"""The bounds of `crosscheck --against`'s comparison of the two robots themselves: frame
placements, body inertias and joint limits, from the written precision and the robot's size.

A converter writes every number to DIGITS_WRITTEN significant digits, each off by up to
WRITTEN = half a unit of the last digit, 5e-6 of itself. Along a chain of `depth` written
placements (from the world to the deepest body):

- each placement's rotation (a quaternion, four components of at most 1, each off by up to
  WRITTEN) turns its frame by up to 4 x WRITTEN; each joint's axis (three components) is
  off by up to sqrt(3) x WRITTEN in direction, which turns everything below it by that
  times the joint's angle (at most q_max): per placement up to (4 + sqrt(3) q_max) WRITTEN,
  over the chain `depth` times that (the angle bound);
- each offset is off by up to sqrt(3) x WRITTEN of its length, at most the robot's reach;
  each turned frame moves every point below it by its angle times a lever of at most the
  reach: the length bound is depth x (4 + sqrt(3) q_max + sqrt(3)) x WRITTEN x reach.

The bounds are fixed from the two models' sizes before anything is compared; a 1 mm move
or a 1e-3 rad turn of a joint in a robot of a metre and a few links exceeds them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from validate.checks.check import Tolerance
from validate.checks.tolerances import DIGITS_WRITTEN

WRITTEN = 0.5 * 10.0 ** (1 - DIGITS_WRITTEN)  # 5e-6: half a unit of the 6th digit
# Round-off of composing a few dozen placements in float64, far below WRITTEN.
ROUNDOFF = 64 * 2.0**-52


@dataclass(frozen=True)
class KinematicBounds:
    """Each compared quantity's bound, with its reason (see the module).

    Attributes:
        length: Anchors, body origins, centres of mass [m].
        angle: Joint axes and body frames' rotations [rad].
        mass: Relative to the body's mass.
        inertia: Relative to the largest entry of the body's rotational inertia.
        limit: Relative to the limit's own size.
    """

    length: Tolerance
    angle: Tolerance
    mass: Tolerance
    inertia: Tolerance
    limit: Tolerance


def kinematic_bounds(reach: float, depth: int, q_max: float) -> KinematicBounds:
    """The bounds of a robot `reach` [m] long with `depth` placements in its longest
    chain, its joints turned by at most `q_max` [rad] in the configurations compared."""
    depth = max(depth, 1)
    turn = (4 + math.sqrt(3) * q_max) * WRITTEN
    angle = depth * turn + ROUNDOFF
    length = depth * (turn + math.sqrt(3) * WRITTEN) * reach + ROUNDOFF * reach
    at_zero = depth * 4 * WRITTEN  # at q = 0 no axis error has turned anything
    inertia = WRITTEN + 2 * at_zero + ROUNDOFF
    digits = f"{DIGITS_WRITTEN} significant digits written, each off by up to {WRITTEN:g}"
    return KinematicBounds(
        length=Tolerance(
            length,
            "m",
            f"{depth} placements x (4 + sqrt(3) x {q_max:.3g} rad + sqrt(3)) x {WRITTEN:g} x "
            f"the reach {reach:.4g} m: {digits} of itself; each written rotation turns its "
            "frame by up to 4x that, each axis by sqrt(3)x that times the joint's angle, "
            "each offset is off by sqrt(3)x that of its length; a lever is at most the reach",
        ),
        angle=Tolerance(
            angle,
            "rad",
            f"{depth} placements x (4 + sqrt(3) x {q_max:.3g} rad) x {WRITTEN:g}: {digits} "
            "(a quaternion's four components turn its frame by up to 4x that, an axis's "
            "three by sqrt(3)x that, times the joint's angle)",
        ),
        mass=Tolerance(
            WRITTEN + ROUNDOFF,
            "relative",
            f"{digits} of itself; a merged body's mass is a sum of written masses",
        ),
        inertia=Tolerance(
            inertia,
            "relative",
            f"{WRITTEN:g} + 2 x {depth} x 4 x {WRITTEN:g}: {digits}; the written moments' and "
            "their frame turned (at q = 0) by the written rotations above it, on both sides "
            "of R I R^T; of the largest entry",
        ),
        limit=Tolerance(WRITTEN + ROUNDOFF, "relative", f"{digits} of itself"),
    )
