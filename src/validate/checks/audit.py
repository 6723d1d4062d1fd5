"""The model audit: the model file encodes the scenario's arm, placed and driven as the book's."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from validate.arm import closed_form
from validate.arm.closed_form import DynamicsTerms
from validate.arm.params import UNITS, Arm
from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, make_check
from validate.checks.stage import Evidence, Stage
from validate.engines import mujoco_model
from validate.engines.mujoco_arm import ArmFacts

# The arm configurations (theta1, theta2) [rad] at which the identified arm's M and G are
# held to MuJoCo's, fixed before any run: theta2 over a whole turn, so cos theta2 (in M11
# and M12) and sin theta2 take both signs, and theta1 with it, so that gravity's cos theta1
# and cos(theta1 + theta2) do; none is a multiple of pi/2 but the straight arm.
IDENTIFICATION_THETA = ((0.0, 0.0), (0.7, 1.2), (-1.9, 2.5), (2.6, -0.8), (-0.4, -2.9))


def audit_parameters(model: Arm, scenario: Arm) -> Check:
    """The model's l1, l2, m1, m2, g against the scenario's, by relative difference."""
    # Signed, so the detail says which way the model is off.
    deviations = {
        key: (getattr(model, key) - getattr(scenario, key)) / abs(getattr(scenario, key))
        for key in UNITS
    }
    worst = max(abs(d) for d in deviations.values())
    off = [
        f"{key}: model {getattr(model, key):.10g} {UNITS[key]}, scenario "
        f"{getattr(scenario, key):.10g} {UNITS[key]} ({deviations[key]:+.3g} relative)"
        for key in UNITS
        if abs(deviations[key]) > tolerances.ARM_PARAMETERS.value
    ]
    detail = "; ".join(off) if off else "l1, l2, m1, m2 and g match the scenario"
    return make_check(
        CheckId.ARM_PARAMETERS,
        worst,
        tolerances.ARM_PARAMETERS,
        meaning="the model file encodes the scenario's lengths, masses and gravity",
        detail=detail,
    )


def position_atol(arm: Arm) -> float:
    """The distance [m] within which a point is "at" another: POSITION_RTOL of the reach."""
    return tolerances.POSITION_RTOL * (arm.l1 + arm.l2)


def stray_masses(f: ArmFacts) -> list[str]:
    """The bodies whose mass sits neither on joint 2's axis nor at the end effector (nor,
    on link 1, on joint 1's axis, where it never moves), one clause each naming the body."""
    atol = position_atol(f.arm)
    return [
        f"body '{b.body}' (link {b.joint}) holds {b.mass:.6g} kg {b.offset:.3g} m from {b.at}"
        for b in f.masses
        if b.mass > 0 and b.offset > atol
    ]


def spread_masses(f: ArmFacts) -> list[str]:
    """The bodies whose own inertia is too large for a point mass, one clause each.

    The book's masses are points: a body's inertia I about its own centre adds I alpha to
    the torques beside the point masses' m l^2 alpha, so it is judged relative to m l^2
    for its mass m and the arm's shorter link l (its smallest lever).
    """
    scale = min(f.arm.l1, f.arm.l2) ** 2
    found = []
    for b in f.masses:
        if b.inertia <= tolerances.PSEUDO_INERTIA_MAX * b.mass * scale:
            continue
        # A massless body with an inertia is a rotor the book does not have.
        share = f"{b.inertia / (b.mass * scale):.3g} m l^2" if b.mass > 0 else "and no mass"
        found.append(f"body '{b.body}' has inertia {b.inertia:.3g} kg*m^2 ({share})")
    return found


def _assumptions(f: ArmFacts) -> list[tuple[str, bool, str]]:
    """(assumption, holds, what the model has) for each of the book's "off" switches."""

    def zeros(values: tuple[float, ...]) -> bool:
        return all(abs(v) <= tolerances.EXACT_ATOL for v in values)

    gx, gy, gz = f.gravity
    stray, spread = stray_masses(f), spread_masses(f)
    return [
        (
            "gravity along -y",
            abs(gx) <= tolerances.EXACT_ATOL and abs(gz) <= tolerances.EXACT_ATOL and gy < 0,
            f"gravity = {f.gravity}",
        ),
        (
            "hinge axes along +z",
            all(
                np.allclose(a, (0, 0, 1), rtol=0, atol=tolerances.EXACT_ATOL) for a in f.hinge_axes
            ),
            f"axes = {f.hinge_axes}",
        ),
        (
            "masses only at joint 2 (m1) and at the end effector (m2)",
            not stray,
            "; ".join(stray),
        ),
        (
            f"point masses (inertia <= {tolerances.PSEUDO_INERTIA_MAX:g} m l^2 for a body of "
            "mass m, l the shorter link)",
            not spread,
            "; ".join(spread),
        ),
        ("no joint damping", zeros(f.damping), f"damping = {f.damping} N*m*s/rad"),
        ("no armature", zeros(f.armature), f"armature = {f.armature} kg*m^2"),
        ("no friction loss", zeros(f.frictionloss), f"frictionloss = {f.frictionloss} N*m"),
        ("no joint springs", zeros(f.stiffness), f"stiffness = {f.stiffness} N*m/rad"),
        ("no joint limits", not any(f.limited), f"limited = {f.limited}"),
        ("no contacts", not f.contact_pairs, "contacts are enabled and geoms can collide"),
        (
            "motor gear 1",
            zeros(tuple(g - 1 for g in f.gear)) and f.gear_extra <= tolerances.EXACT_ATOL,
            f"gear = {f.gear}",
        ),
        (
            "plain torque motors",
            zeros(tuple(g - 1 for g in f.gain)) and not f.bias,
            f"gain = {f.gain}, bias = {f.bias}",
        ),
        ("no control limits", not any(f.ctrl_limited), f"ctrllimited = {f.ctrl_limited}"),
        ("no force limits", not any(f.force_limited), f"forcelimited = {f.force_limited}"),
        ("no fluid forces", f.fluid <= tolerances.EXACT_ATOL, f"density/viscosity up to {f.fluid}"),
        (
            "joint 1 at the origin",
            max(abs(x) for x in f.base) <= position_atol(f.arm),
            f"joint 1 at {f.base} m",
        ),
        (
            "angles from +x (both links along +x at theta = 0)",
            max(abs(a) for a in f.zero_angles) <= tolerances.EXACT_ATOL,
            f"at theta = 0 link 1 points {f.zero_angles[0]:.6g} rad from +x and link 2 "
            f"{f.zero_angles[1]:.6g} rad from link 1",
        ),
        ("gravity and actuation enabled", not f.disabled, f"disabled: {', '.join(f.disabled)}"),
        (
            "no gravity compensation",
            f.gravcomp <= tolerances.EXACT_ATOL,
            f"gravcomp up to {f.gravcomp}",
        ),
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


def audit_assumptions(f: ArmFacts) -> Check:
    """The book's modelling assumptions, each of which the model must keep."""
    items = _assumptions(f)
    broken = [f"{name}: {have}" for name, holds, have in items if not holds]
    detail = "; ".join(broken) if broken else f"all {len(items)} assumptions hold"
    return make_check(
        CheckId.ASSUMPTIONS,
        len(broken),
        tolerances.ASSUMPTIONS,
        meaning="the arm is placed and driven as the book's: base at the origin, angles from "
        "+x, point masses at joint 2 and the end effector only, gravity acting, plain torque "
        "motors, and no contacts, limits, damping, armature, friction, springs or constraints",
        detail=detail,
    )


def _relative_gap(book: FloatArray, engine: FloatArray) -> tuple[float, int]:
    """max |engine - book| over max |book| (0 when both vanish), and the worst flat index."""
    diff = np.abs(engine - book)
    worst = int(np.argmax(diff))
    scale = float(np.abs(book).max())
    if scale == 0.0:
        return (0.0 if diff.max() == 0.0 else math.inf), worst
    return float(diff.max()) / scale, worst


def audit_identification(book: DynamicsTerms, engine: DynamicsTerms) -> Check:
    """The identified arm's M(theta) and G(theta) against MuJoCo's, at IDENTIFICATION_THETA.

    Args:
        book: closed_form.terms of the identified arm at IDENTIFICATION_THETA.
        engine: MuJoCo's terms (mujoco_model.dynamics_terms) at the same states.
    """
    mass, k_mass = _relative_gap(book.mass, engine.mass)
    gravity, k_gravity = _relative_gap(book.gravity, engine.gravity)
    if mass >= gravity:
        k, ij = divmod(k_mass, 4)
        where = f"M{ij // 2 + 1}{ij % 2 + 1} (mass matrix) gap {mass:.3g} of max |M|"
    else:
        k, j = divmod(k_gravity, 2)
        where = f"G{j + 1} (gravity) gap {gravity:.3g} of max |G|"
    theta = IDENTIFICATION_THETA[k]
    return make_check(
        CheckId.IDENTIFICATION,
        max(mass, gravity),
        tolerances.IDENTIFICATION,
        meaning="the arm identified in the model (l1, l2, m1, m2, g) is the arm MuJoCo "
        f"simulates: its M and G by (3.14)/(3.21) are MuJoCo's at {len(IDENTIFICATION_THETA)} "
        "configurations",
        detail=f"largest: {where}, at theta = ({theta[0]:g}, {theta[1]:g}) rad",
    )


@dataclass(frozen=True)
class Audit:
    """The model audit's three checks."""

    parameters: Check
    identification: Check
    assumptions: Check


class AuditStage(Stage):
    """The model file encodes the scenario's arm, is that arm to MuJoCo, and keeps the
    book's assumptions."""

    def run(self, evidence: Evidence) -> Audit:
        theta = np.array(IDENTIFICATION_THETA)
        still = np.zeros_like(theta)
        engine, _ = mujoco_model.dynamics_terms(evidence.model, theta, still)
        return Audit(
            parameters=audit_parameters(evidence.facts.arm, evidence.scenario.arm),
            identification=audit_identification(
                closed_form.terms(theta, still, evidence.facts.arm), engine
            ),
            assumptions=audit_assumptions(evidence.facts),
        )

    def checks(self, result: Audit, evidence: Evidence) -> tuple[Check, ...]:
        return (result.parameters, result.identification, result.assumptions)
