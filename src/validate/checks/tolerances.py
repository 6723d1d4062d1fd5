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
# What the user accepts of the simulated end effector's distance from the commanded point,
# unless the scenario declares its own ([checks] tracking_tolerance) [m per m of path].
TRACKING_PER_METRE = 1e-6


def tracking_tolerance(declared: float | None, length: float) -> Tolerance:
    """The tracking error [m] the user accepts: declared, or 1e-6 m per metre of path."""
    if declared is not None:
        return Tolerance(
            declared,
            "m",
            "the scenario's [checks] tracking_tolerance: what its author accepts at its dt, "
            "whatever the dt (the bound does not grow with it)",
        )
    return Tolerance(
        TRACKING_PER_METRE * length,
        "m",
        f"what the harness accepts unless the scenario declares [checks] tracking_tolerance: "
        f"{TRACKING_PER_METRE:g} m per metre of path ({length:.4g} m here), at any dt; a "
        "simulator error that small is far below what the book's point-mass model leaves out",
    )


# Solution verification (Roache's grid-convergence index, ASME V&V 20): the run repeated
# at dt/2 and dt/4. An error of the integrator's alone falls by 2^p a halving and vanishes
# under Richardson extrapolation, up to the next order's share of it, which shrinks as
# O(dt); an error of the model's physics stays whole. The extrapolated error must be
# below this share of the error at dt (or at round-off).
EXTRAPOLATION_SHARE = 0.1
# float64 round-off in a quantity of scale X after N steps: at most about N eps X; ten times
# that is the floor below which differences between the runs are noise, not truncation.
ROUNDOFF_STEPS_FACTOR = 10.0
EPS = 2.220446049250313e-16


def roundoff_floor(scale: float, steps: int) -> float:
    """The round-off floor of a quantity of size `scale` after `steps` steps (its unit)."""
    return ROUNDOFF_STEPS_FACTOR * steps * EPS * scale


ORDER = Tolerance(
    0.15,
    "order",
    "an integrator of order p shows p plus a share of the next order that shrinks with dt; "
    "0.15 accepts that share in the asymptotic range, and a method one order off (a torque "
    "held at the step's start, Euler called RK4) misses by at least 0.85",
)


def extrapolation_tolerance(error_at_dt: float, floor: float, unit: str) -> Tolerance:
    """What may remain of an error after Richardson extrapolation to dt -> 0."""
    bound = max(EXTRAPOLATION_SHARE * error_at_dt, floor)
    return Tolerance(
        bound,
        unit,
        f"an error of the integrator's alone vanishes as dt -> 0 up to the next order's "
        f"share, so at most {EXTRAPOLATION_SHARE:g} of the error at dt ({error_at_dt:.3g} "
        f"{unit}) or the round-off floor {floor:.3g} {unit} may remain; an error of the "
        "model's physics stays whole",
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
EQUATIONS_MISPRINTS = Tolerance(
    0.0,
    "equations",
    "whether a printed equation agrees with RNEA is a fact of its text: each either agrees "
    "to round-off or misses by a whole term (~10 N*m), far either side of the EQUATIONS "
    "bound, so every equation that changes status is counted and none may",
)
# What the user accepts of the energy balance's residual |E(t) - E(0) - W(t)|: a millionth
# of the work exchanged (as the tracking tolerance accepts a millionth of the path per
# metre), plus the round-off floor of the running sum.
ENERGY_RTOL = 1e-6


def energy_tolerance(scale: float, steps: int) -> Tolerance:
    """The energy-balance bound [J] for a run of `steps` steps exchanging up to `scale` J."""
    floor = roundoff_floor(scale, steps)
    bound = ENERGY_RTOL * scale + floor
    return Tolerance(
        bound,
        "J",
        f"what the harness accepts: {ENERGY_RTOL:g} of the largest work exchanged, max|W| = "
        f"{scale:.4g} J, plus the round-off floor {floor:.3g} J of {steps} steps; the same at "
        "any dt (whether the residual is the integrator's is the solution verification's "
        "question)",
    )


CONTINUOUS_TIME = Tolerance(
    1e-9,
    "m",
    "fourth order: C dt^4 with C = 1.0 m/s^4 on Example 3A (1.0e-8 m at 10 ms), so 1e-12 m "
    "at 1 ms (measured 8.9e-13 m; up to 6e-11 m on the shipped scenarios); torques held at "
    "midpoints (second order, 4.6e-7 m) miss it by 460x",
)
