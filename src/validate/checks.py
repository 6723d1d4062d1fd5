"""Checks: a value, a tolerance, a unit, a verdict, and why the tolerance is what it is.

Every tolerance is a named :class:`Tolerance` whose `reason` says where its size comes
from. Tests assert these same checks, at these same tolerances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from validate.arrays import FloatArray
from validate.facts import ModelFacts
from validate.scenario import Arm


@dataclass(frozen=True)
class Tolerance:
    """A bound with its unit and the reason for its size."""

    value: float
    unit: str
    reason: str


@dataclass(frozen=True)
class Check:
    """One verdict of the harness.

    Attributes:
        name: Stable identifier, e.g. "torque: analytic vs RNEA".
        value: What was measured, in `unit`.
        tolerance: The bound `value` must not exceed.
        unit: Unit of value and tolerance.
        passed: value <= tolerance (and value is finite).
        meaning: One line on what the check establishes.
        detail: What this run found, naming the culprit when it fails.
        reason: Why the tolerance has its size.
    """

    name: str
    value: float
    tolerance: float
    unit: str
    passed: bool
    meaning: str
    detail: str
    reason: str


def make_check(name: str, value: float, tol: Tolerance, *, meaning: str, detail: str) -> Check:
    """A check that passes when `value` is finite and at most `tol.value`."""
    value = float(value)
    return Check(
        name=name,
        value=value,
        tolerance=tol.value,
        unit=tol.unit,
        passed=bool(math.isfinite(value) and value <= tol.value),
        meaning=meaning,
        detail=detail,
        reason=tol.reason,
    )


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


def audit_parameters(model: Arm, scenario: Arm) -> Check:
    """The model's l1, l2, m1, m2, g against the scenario's, by relative difference."""
    units = {"l1": "m", "l2": "m", "m1": "kg", "m2": "kg", "g": "m/s^2"}
    # Signed, so the detail says which way the model is off.
    deviations = {
        key: (getattr(model, key) - getattr(scenario, key)) / abs(getattr(scenario, key))
        for key in units
    }
    worst = max(abs(d) for d in deviations.values())
    off = [
        f"{key}: model {getattr(model, key):.10g} {units[key]}, scenario "
        f"{getattr(scenario, key):.10g} {units[key]} ({deviations[key]:+.3g} relative)"
        for key in units
        if abs(deviations[key]) > ARM_PARAMETERS.value
    ]
    detail = "; ".join(off) if off else "l1, l2, m1, m2 and g match the scenario"
    return make_check(
        "model audit: arm parameters",
        worst,
        ARM_PARAMETERS,
        meaning="the model file encodes the scenario's lengths, masses and gravity",
        detail=detail,
    )


def _assumptions(f: ModelFacts) -> list[tuple[str, bool, str]]:
    """(assumption, holds, what the model has) for each of the book's "off" switches."""

    def zeros(values: tuple[float, ...]) -> bool:
        return all(abs(v) <= EXACT_ATOL for v in values)

    gx, gy, gz = f.gravity
    return [
        (
            "gravity along -y",
            abs(gx) <= EXACT_ATOL and abs(gz) <= EXACT_ATOL and gy < 0,
            f"gravity = {f.gravity}",
        ),
        (
            "hinge axes along +z",
            all(np.allclose(a, (0, 0, 1), rtol=0, atol=EXACT_ATOL) for a in f.hinge_axes),
            f"axes = {f.hinge_axes}",
        ),
        ("m1 at joint 2", f.m1_offset <= EXACT_ATOL, f"m1 is {f.m1_offset:.3g} m from joint 2"),
        (
            "m2 at the end effector",
            f.m2_offset <= EXACT_ATOL,
            f"m2 is {f.m2_offset:.3g} m from the end-effector site",
        ),
        (
            f"point masses (inertia <= {PSEUDO_INERTIA_MAX:g} kg*m^2)",
            f.max_inertia <= PSEUDO_INERTIA_MAX,
            f"largest body inertia {f.max_inertia:.3g} kg*m^2",
        ),
        ("no joint damping", zeros(f.damping), f"damping = {f.damping} N*m*s/rad"),
        ("no armature", zeros(f.armature), f"armature = {f.armature} kg*m^2"),
        ("no friction loss", zeros(f.frictionloss), f"frictionloss = {f.frictionloss} N*m"),
        ("no joint springs", zeros(f.stiffness), f"stiffness = {f.stiffness} N*m/rad"),
        ("no joint limits", not any(f.limited), f"limited = {f.limited}"),
        ("no contacts", not f.contact_pairs, "contacts are enabled and geoms can collide"),
        (
            "motor gear 1",
            zeros(tuple(g - 1 for g in f.gear)) and f.gear_extra <= EXACT_ATOL,
            f"gear = {f.gear}",
        ),
        (
            "plain torque motors",
            zeros(tuple(g - 1 for g in f.gain)) and not f.bias,
            f"gain = {f.gain}, bias = {f.bias}",
        ),
        ("no control limits", not any(f.ctrl_limited), f"ctrllimited = {f.ctrl_limited}"),
        ("no force limits", not any(f.force_limited), f"forcelimited = {f.force_limited}"),
        ("no fluid forces", f.fluid <= EXACT_ATOL, f"density/viscosity up to {f.fluid}"),
        (
            "joint 1 at the origin",
            max(abs(x) for x in f.base) <= EXACT_ATOL,
            f"joint 1 at {f.base} m",
        ),
        (
            "angles from +x (both links along +x at theta = 0)",
            max(abs(a) for a in f.zero_angles) <= EXACT_ATOL,
            f"at theta = 0 link 1 points {f.zero_angles[0]:.6g} rad from +x and link 2 "
            f"{f.zero_angles[1]:.6g} rad from link 1",
        ),
        ("gravity and actuation enabled", not f.disabled, f"disabled: {', '.join(f.disabled)}"),
        ("no gravity compensation", f.gravcomp <= EXACT_ATOL, f"gravcomp up to {f.gravcomp}"),
        (
            "motors without dynamics",
            not f.actuator_dynamics,
            "an actuator has activation dynamics or a non-fixed gain",
        ),
        (
            "no equality constraints, tendons or contact pairs",
            f.constraints == 0,
            f"{f.constraints} equality constraints, tendons and contact pairs",
        ),
    ]


def audit_assumptions(f: ModelFacts) -> Check:
    """The book's modelling assumptions, each of which the model must keep."""
    items = _assumptions(f)
    broken = [f"{name}: {have}" for name, holds, have in items if not holds]
    detail = "; ".join(broken) if broken else f"all {len(items)} assumptions hold"
    return make_check(
        "model audit: book assumptions",
        len(broken),
        ASSUMPTIONS,
        meaning="the arm is placed and driven as the book's: base at the origin, angles from "
        "+x, point masses, gravity acting, plain torque motors, and no contacts, limits, "
        "damping, armature, friction, springs or constraints",
        detail=detail,
    )


def torque_agreement(name: str, reference: FloatArray, other: FloatArray, t: FloatArray) -> Check:
    """Max |reference - other| over all states and both joints."""
    diff = np.abs(reference - other)
    k, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
    return make_check(
        f"torque: analytic vs {name}",
        float(diff[k, j]),
        TORQUE_CROSSCHECK,
        meaning=f"(3.14)/(3.21) and {name} give the same joint torques on every state",
        detail=f"largest at tau{j + 1}, t = {t[k]:.3f} s, over {len(t)} states",
    )


def tracking(
    max_error: float, t_worst: float, integrator: str, dt: float, *, tol: Tolerance = TRACKING
) -> Check:
    """Max distance of the simulated end effector from the commanded point."""
    return make_check(
        "tracking: max end-effector error",
        max_error,
        tol,
        meaning="MuJoCo, driven open loop by the analytic torques, keeps the end effector on "
        "the commanded point of the straight path",
        detail=f"{integrator} at dt = {dt:g} s; largest at t = {t_worst:.3f} s",
    )


def mujoco_warnings(found: tuple[str, ...]) -> Check:
    """MuJoCo warnings raised by any MuJoCo call of the run.

    Args:
        found: 'mjWARN_NAME (count)' entries, then MuJoCo's warning texts, as returned by
            the MuJoCo adapter. The value counts the kinds of warning; where only texts were
            caught (calls whose MjData is not kept), it counts the distinct texts.
    """
    kinds = [w for w in found if w.startswith("mjWARN_")]
    return make_check(
        "MuJoCo warnings",
        len(kinds) if kinds else len(found),
        WARNINGS,
        meaning="MuJoCo raised no warning in any call of the run",
        detail="; ".join(found) if found else "none",
    )


# --- Verification depth (issue 4): terms, round trip, printed equations, energy, orders. ---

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


def term_agreement(term: str, value: float, tol: Tolerance, *, detail: str) -> Check:
    """One term of tau = M alpha + c + G (or MuJoCo's passive forces): book vs the engines."""
    return make_check(
        f"term: {term}",
        value,
        tol,
        meaning=f"the {term} of the scenario's arm by the book (3.14)/(3.21) is the one "
        "Pinocchio and MuJoCo compute from the model"
        if term != "passive forces"
        else "MuJoCo adds no passive forces (damping, springs, fluid): the book has none",
        detail=detail,
    )


def round_trip(value: float, *, detail: str) -> Check:
    """mj_forward with the torques, then mj_inverse of its qacc, gives the torques back."""
    return make_check(
        "round trip: mj_forward -> mj_inverse",
        value,
        ROUND_TRIP,
        meaning="MuJoCo's forward and inverse dynamics of the model invert each other, and "
        "its motors apply ctrl as the joint torque",
        detail=detail,
    )


def book_equations(value: float, *, detail: str) -> Check:
    """The book's printed (3.10)-(3.21), or their corrections, against RNEA."""
    return make_check(
        "book equations: printed or corrected vs RNEA",
        value,
        EQUATIONS,
        meaning="every printed intermediate equation agrees with RNEA, or has a corrected "
        "form that does",
        detail=detail,
    )


def energy_balance(source: str, value: float, tol: Tolerance, *, detail: str) -> Check:
    """Work of the joint torques against the change of energy by `source`."""
    return make_check(
        f"energy: work vs {source}",
        value,
        tol,
        meaning=f"the work of the joint torques equals the change of kinetic plus potential "
        f"energy ({source}) over the run",
        detail=detail,
    )


def convergence_order(label: str, observed: float, expected: int, *, detail: str) -> Check:
    """Observed order of accuracy of one variant against theory's."""
    return make_check(
        f"convergence order: {label}",
        abs(observed - expected),
        ORDER,
        meaning=f"the error of '{label}' shrinks as dt^{expected}, as theory says",
        detail=detail,
    )


def continuous_time_accuracy(value: float, *, detail: str) -> Check:
    """Both continuous-time runs at dt = 1 ms."""
    return make_check(
        "convergence: continuous-time runs at 1 ms",
        value,
        CONTINUOUS_TIME,
        meaning="with the torque at each RK4 stage's own time, MuJoCo's RK4 and the "
        "harness's reference RK4 stay on the path to 1e-9 m at dt = 1 ms",
        detail=detail,
    )
