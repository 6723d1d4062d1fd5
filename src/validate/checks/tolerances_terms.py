"""The bounds of the verification-depth checks that compare terms and equations: the
mass matrix, the velocity and gravity terms, the passive forces, the forward -> inverse
round trip, and the book's printed equations. Each is the torque cross-check's form,
an absolute floor plus round-off of the problem's own scale
(:func:`validate.checks.tolerances.floor_plus_roundoff`)."""

from __future__ import annotations

from validate.checks.check import Tolerance
from validate.checks.tolerances import MASS_ATOL, TORQUE_ATOL, floor_plus_roundoff

_TERM = "the largest torque or torque term"


def term_mass_tolerance(scale: float) -> Tolerance:
    """The mass-matrix check's bound [kg*m^2] on entries up to `scale` [kg*m^2]."""
    return floor_plus_roundoff(
        MASS_ATOL,
        scale,
        "kg*m^2",
        "the largest entry of M",
        "round-off of CRBA, qM and (3.14)/(3.21) above a floor that holds the 2e-12 kg*m^2 "
        "the pseudo-inertias add to M11; a 1e-6 relative change of a mass or length moves M "
        "by about 1e-6 of the scale",
    )


def term_torque_tolerance(scale: float) -> Tolerance:
    """The velocity and gravity checks' bound [N*m] on torque terms up to `scale` [N*m]."""
    return floor_plus_roundoff(
        TORQUE_ATOL,
        scale,
        "N*m",
        _TERM,
        "round-off of (3.14)/(3.21), Pinocchio and MuJoCo (Pinocchio's c is nle - G, so its "
        "round-off is of G's size too) above TORQUE_ATOL; the pseudo-inertias add nothing to "
        "either term (rotation about a principal axis, at the masses' centres); a 1e-6 "
        "relative change of a mass, length or g moves them by about 1e-6 of the scale",
    )


def passive_tolerance(scale: float) -> Tolerance:
    """The passive forces' bound [N*m] beside torques up to `scale` [N*m]."""
    return floor_plus_roundoff(
        TORQUE_ATOL,
        scale,
        "N*m",
        _TERM,
        "the torque cross-check's bound, below which no torque of this task is told apart; "
        "the book has no passive forces, and MuJoCo computes exactly 0 without damping, "
        "springs or fluid",
    )


def round_trip_tolerance(scale: float, condition: float) -> Tolerance:
    """The forward -> inverse round trip's bound [N*m] on torques up to `scale` [N*m].

    Args:
        scale: The largest torque or torque term [N*m].
        condition: The largest condition number of M over the states (2-norm).
    """
    return floor_plus_roundoff(
        TORQUE_ATOL,
        scale,
        "N*m",
        _TERM,
        "mj_forward solves M qacc = tau - bias and mj_inverse multiplies back, so they undo "
        "each other but for round-off amplified by at most cond(M); a gear or gain other "
        "than 1, activation dynamics or a clipped ctrl gives back another torque",
        condition,
    )


def equations_tolerance(scale: float) -> Tolerance:
    """The printed equations' bound [N*m] against RNEA on torques up to `scale` [N*m]."""
    return floor_plus_roundoff(
        TORQUE_ATOL,
        scale,
        "N*m",
        "the largest torque or torque part",
        "each equation is a few dozen float64 operations on forces and moments of the "
        "torques' size, and RNEA carries the pseudo-inertias, which TORQUE_ATOL holds; a "
        "misprint changes a whole term",
    )


EQUATIONS_MISPRINTS = Tolerance(
    0.0,
    "equations",
    "whether a printed equation agrees with RNEA is a fact of its text: each either agrees "
    "to round-off or misses by a whole term (~10 N*m), far either side of the "
    "equations bound, so every equation that changes status is counted and none may",
)
