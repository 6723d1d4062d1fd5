"""Every tolerance of the harness, with the reason for its size beside it.

A tolerance is fixed before the run: from float64 round-off and the problem's own scales,
or from what the user declares they accept. Tests assert the checks at these same values.
"""

from __future__ import annotations

from validate.checks.check import Tolerance

ARM_PARAMETERS = Tolerance(
    1e-12,
    "relative",
    "model and scenario hold the same decimal literals, parsed to float64; MuJoCo's compile "
    "adds at most a few ulp (1e-16), and a real change of 1e-6 would still fail",
)
ASSUMPTIONS = Tolerance(0.0, "violations", "each assumption either holds or it does not")
# An assumption stated as "zero" or "at that point" is judged at this absolute bound:
# float64 round-off of quantities of order 1.
EXACT_ATOL = 1e-12
# The pseudo-inertia that MuJoCo needs on each point mass adds to tau1 I1 alpha1 +
# I2 (alpha1 + alpha2) and to tau2 I2 (alpha1 + alpha2), which the closed form lacks. In
# Example 3A |alpha| < 6.5 rad/s^2, so 1e-10 kg*m^2 on each keeps that under 2e-9 N*m:
# about the torque cross-check's bound, which a larger one fails (a task with much larger
# accelerations needs pseudo-inertias below this bound, as the shipped model's 1e-12).
PSEUDO_INERTIA_MAX = 1e-10
TORQUE_CROSSCHECK = Tolerance(
    1e-9,
    "N*m",
    "torques reach 125 N*m; float64 round-off through (3.21) and RNEA is ~1e-13 N*m and the "
    "1e-12 kg*m^2 pseudo-inertias add < 3e-11 N*m (measured gap 7e-12); an effect one "
    "computation has and another lacks (damping, armature, a pseudo-inertia of 1e-10 "
    "kg*m^2 or more, a mass off its point) moves the torques by more than that",
)
TRACKING = Tolerance(
    1e-6,
    "m",
    "a fixed bound for a scenario that declares no tracking_error_constant, borrowed from "
    "Example 3A at dt = 1 ms (measured 4.6e-7 m there); declare the measured C of the "
    "task to get 2 C dt^2 instead",
)
# A scenario declares its measured C (scenario [checks] tracking_error_constant); the bound
# is this factor times C dt^2: twice the error the integrator's order predicts.
TRACKING_MARGIN = 2.0


def tracking_tolerance(constant: float, dt: float, *, scenario: str) -> Tolerance:
    """The tracking bound 2 C dt^2 [m] for a scenario that declares its measured C [m/s^2]."""
    bound = TRACKING_MARGIN * constant * dt * dt
    return Tolerance(
        bound,
        "m",
        "RK4 with controls held at step midpoints is second order: error = C dt^2 with "
        f"C = {constant:g} m/s^2 measured on scenario {scenario!r} (declared in its TOML), so "
        f"{constant * dt * dt:.3g} m at dt = {dt:g} s; the bound is twice that",
    )


WARNINGS = Tolerance(0.0, "warnings", "MuJoCo warns only when something went wrong")


TERM_MASS = Tolerance(
    1e-10,
    "kg*m^2",
    "the 1e-12 kg*m^2 pseudo-inertias add 2e-12 to M11 in both engines (measured gap "
    "2.0e-12), round-off ~1e-15; times |alpha| < 10 rad/s^2, 1e-10 kg*m^2 stays below the "
    "torque bound 1e-9 N*m, and a 1e-6 relative change of a mass or length moves M by > 4e-6",
)
TERM_TORQUE = Tolerance(
    1e-9,
    "N*m",
    "gravity reaches 89 N*m and the velocity terms 13 N*m on Example 3A; round-off through "
    "(3.21), Pinocchio and MuJoCo is ~1e-13 (measured 6e-14); the pseudo-inertias add "
    "nothing to either (a rotation about a principal axis, at the masses' centres); a 1e-6 "
    "relative change of a mass, length or g moves gravity by > 1e-5 N*m",
)
PASSIVE_FORCES = Tolerance(
    1e-9,
    "N*m",
    "the book has no passive forces and MuJoCo computes exactly 0 without damping, springs "
    "or fluid; the bound is the torque cross-check's, below which no torque here is told apart",
)
ROUND_TRIP = Tolerance(
    1e-10,
    "N*m",
    "mj_forward then mj_inverse on one model undo each other but for round-off through the "
    "2x2 factorisation of M: cond(M) ~ 26 times eps times |tau| <= 125 N*m is 7e-13 N*m "
    "(measured 1.4e-14); a gear or gain other than 1 gives back gear x tau instead",
)
EQUATIONS = Tolerance(
    1e-9,
    "N*m",
    "each equation is a few dozen float64 operations on forces of ~100 N (round-off "
    "~1e-13 N*m) and RNEA carries the 1e-12 kg*m^2 pseudo-inertias (measured 4.5e-12 to "
    "6.7e-12 N*m); a misprint changes a term of ~10 N*m",
)
# The energy residual of RK4 with held torques is C dt^4 max|W| (fourth order, relative to
# the work exchanged): C measured 0.29 s^-4 on Example 3A (1.8e-7 J at 10 ms, 1.8e-11 J at
# 1 ms, W up to 62 J) and 0.10, 2.6, 0.21 s^-4 on the other shipped scenarios (the long
# diagonal past the folded elbow is the hardest); the bound takes C = 5 s^-4.
ENERGY_CONSTANT = 5.0
# Round-off in the running sum of work and in E: about 1e-13 of max|W| (reached only
# below 1 ms); the bound allows ten times that.
ENERGY_ROUNDOFF = 1e-12


def energy_tolerance(dt: float, scale: float) -> Tolerance:
    """The energy-balance bound (C dt^4 + round-off) max|W| [J] for RK4 at timestep dt [s]."""
    bound = (ENERGY_CONSTANT * dt**4 + ENERGY_ROUNDOFF) * scale
    return Tolerance(
        bound,
        "J",
        "RK4 with torques held over each step integrates a smooth problem on each step, so "
        f"the residual is fourth order: C dt^4 max|W| with C measured 0.29 s^-4 on Example 3A "
        f"(up to 2.6 s^-4 on the shipped scenarios); the bound takes C = {ENERGY_CONSTANT:g} "
        f"s^-4 plus {ENERGY_ROUNDOFF:g} max|W| for round-off: {bound:.3g} J at dt = {dt:g} s "
        f"with max|W| = {scale:.4g} J; first-order Euler or implicitfast (4e-2 J at 1 ms on "
        "Example 3A) fail it",
    )


ORDER = Tolerance(
    0.15,
    "order",
    "measured slopes on Example 3A are 0.996 to 1.001 (first order), 2.000 and 3.985 (and "
    "0.95 to 1.04, 2.00, 3.92 to 3.99 on the shipped scenarios); a variant one order off "
    "misses by 0.85",
)
CONTINUOUS_TIME = Tolerance(
    1e-9,
    "m",
    "fourth order: C dt^4 with C = 1.0 m/s^4 on Example 3A (1.0e-8 m at 10 ms), so 1e-12 m "
    "at 1 ms (measured 8.9e-13 m; up to 6e-11 m on the shipped scenarios); torques held at "
    "midpoints (second order, 4.6e-7 m) miss it by 460x",
)
