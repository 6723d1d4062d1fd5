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
# The pseudo-inertia that MuJoCo needs on each point mass adds I * alpha to the torques;
# with |alpha| < 10 rad/s^2 here, 1e-10 kg*m^2 keeps that below 1e-9 N*m, the torque
# cross-check's bound.
PSEUDO_INERTIA_MAX = 1e-10
TORQUE_CROSSCHECK = Tolerance(
    1e-9,
    "N*m",
    "torques reach 125 N*m; float64 round-off through (3.21) and RNEA is ~1e-13 N*m and the "
    "1e-12 kg*m^2 pseudo-inertias add < 3e-11 N*m (measured gap 7e-12); a 1e-6 relative "
    "error in any mass or length moves the torques by > 1e-5 N*m",
)
TRACKING = Tolerance(
    1e-6,
    "m",
    "RK4 with controls held at step midpoints is second order: error = C dt^2 with "
    "C = 0.46 m/s^2 measured on this path (4.6e-5 m at 10 ms, 4.6e-9 m at 0.1 ms), so "
    "4.6e-7 m at 1 ms; 1e-6 m is about twice that",
)
# Other scenarios declare their own measured C (scenario [checks] tracking_error_constant);
# the bound is this factor times C dt^2, the same margin as TRACKING's (1e-6 / 4.6e-7).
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
    deviations = {}
    for key in units:
        have, want = getattr(model, key), getattr(scenario, key)
        deviations[key] = abs(have - want) / abs(want)
    worst = max(deviations.values())
    off = [
        f"{key}: model {getattr(model, key):.10g} {units[key]}, scenario "
        f"{getattr(scenario, key):.10g} {units[key]} ({deviations[key]:+.3g} relative)"
        for key in units
        if deviations[key] > ARM_PARAMETERS.value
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
        meaning="massless links, point masses, and contacts, limits, damping, armature, "
        "friction, springs, gear, control limits all as the book has them",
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
    """MuJoCo warnings raised during inverse dynamics and the simulation.

    Args:
        found: 'mjWARN_NAME (count)' entries, then MuJoCo's warning texts, as returned by
            the MuJoCo adapter; the value counts the kinds of warning.
    """
    kinds = [w for w in found if w.startswith("mjWARN_")]
    return make_check(
        "MuJoCo warnings",
        len(kinds),
        WARNINGS,
        meaning="MuJoCo raised no warning during inverse dynamics or the simulation",
        detail="; ".join(found) if found else "none",
    )
