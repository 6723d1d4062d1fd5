"""The model audit: the model file encodes the scenario's arm, placed and driven as the book's."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from validate.arm.params import UNITS, Arm
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, make_check
from validate.checks.stage import Evidence, Stage
from validate.engines.mujoco_arm import ArmFacts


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


def _assumptions(f: ArmFacts) -> list[tuple[str, bool, str]]:
    """(assumption, holds, what the model has) for each of the book's "off" switches."""

    def zeros(values: tuple[float, ...]) -> bool:
        return all(abs(v) <= tolerances.EXACT_ATOL for v in values)

    gx, gy, gz = f.gravity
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
            "m1 at joint 2",
            f.m1_offset <= tolerances.EXACT_ATOL,
            f"m1 is {f.m1_offset:.3g} m from joint 2",
        ),
        (
            "m2 at the end effector",
            f.m2_offset <= tolerances.EXACT_ATOL,
            f"m2 is {f.m2_offset:.3g} m from the end-effector site",
        ),
        (
            f"point masses (inertia <= {tolerances.PSEUDO_INERTIA_MAX:g} kg*m^2)",
            f.max_inertia <= tolerances.PSEUDO_INERTIA_MAX,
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
            max(abs(x) for x in f.base) <= tolerances.EXACT_ATOL,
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
        "+x, point masses, gravity acting, plain torque motors, and no contacts, limits, "
        "damping, armature, friction, springs or constraints",
        detail=detail,
    )


@dataclass(frozen=True)
class Audit:
    """The model audit's two checks."""

    parameters: Check
    assumptions: Check


class AuditStage(Stage):
    """The model file encodes the scenario's arm and keeps the book's assumptions."""

    def run(self, evidence: Evidence) -> Audit:
        return Audit(
            parameters=audit_parameters(evidence.facts.arm, evidence.scenario.arm),
            assumptions=audit_assumptions(evidence.facts),
        )

    def checks(self, result: Audit, evidence: Evidence) -> tuple[Check, ...]:
        return (result.parameters, result.assumptions)
