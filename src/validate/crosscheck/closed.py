"""The third computation: the closed-form two-link dynamics with link inertias.

For a planar two-hinge arm (such as example-robot-data's double pendulum) the closed
form of :mod:`validate.arm.link_inertia` is checked against RNEA (rigid body) and
against `mj_inverse` with contacts and constraints off, its joint terms (armature,
damping, springs) added. It covers the joints' own passive forces; it declines tendon
springs and dampers, gravity compensation and fluid forces, which are switched off in
MuJoCo for that comparison (the attribution measures them) and named in its reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from validate.arm import link_inertia
from validate.arm.link_inertia import PlanarTwoLink
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.crosscheck.attribution import Pair
from validate.engines import inertial, mujoco_arm

# What mj_inverse is given without, for the closed form: every force it does not model.
_MUJOCO_OFF = ("contacts", "constraints", "gravcomp", "fluid", "tendons")


@dataclass(frozen=True)
class ClosedForm:
    """The third computation, for a planar two-hinge arm (else `reason` says why not)."""

    reason: str
    arm: PlanarTwoLink | None = None
    vs_rnea: float = float("nan")
    vs_mujoco: float = float("nan")
    declined: str = ""


def _declined(pair: Pair) -> str:
    facts = inertial.passive_facts(pair.mj_model)
    has = []
    if facts.tendons:
        has.append(f"tendon springs/dampers {[t for t, _, _ in facts.tendons]}")
    if facts.gravcomp:
        has.append(f"gravity compensation of {[b for b, _ in facts.gravcomp]}")
    if facts.fluid:
        has.append(f"fluid forces (density {facts.density:g}, viscosity {facts.viscosity:g})")
    if not has:
        return ""
    return (
        f"declined: {'; '.join(has)}: the closed form has joint terms only; switched off "
        "in mj_inverse for this comparison (the attribution measures them)"
    )


def closed_form(pair: Pair) -> ClosedForm:
    """The closed form on the pair's states, against both libraries (or why not)."""
    arm = mujoco_arm.planar_two_link(pair.mj_model)
    if isinstance(arm, str):
        return ClosedForm(reason=f"not a planar two-link arm: {arm}")
    parts = link_inertia.torques(pair.q, pair.qd, pair.qdd, arm)
    # RNEA with MuJoCo's gravity, as the closed form's parameters have it, and no
    # armature: the rigid body alone. mj_inverse without contacts, constraints and the
    # forces the closed form declines: the rigid body plus the joint terms.
    rnea = pair.rnea(("armature", "gravity"))
    mujoco_tau = pair.mujoco(_MUJOCO_OFF)
    return ClosedForm(
        reason="planar two-hinge arm: parameters read from MuJoCo's compiled model at q = 0",
        arm=arm,
        vs_rnea=float(np.abs(parts.rigid - rnea).max()),
        vs_mujoco=float(np.abs(parts.total - mujoco_tau).max()),
        declined=_declined(pair),
    )


def checks(closed: ClosedForm, tol: Tolerance, n: int) -> list[Check]:
    """The closed form's two checks, or none when it does not apply."""
    if closed.arm is None:
        return []
    off = "contacts and constraints off in MuJoCo; the closed form adds armature, damping "
    off += "and springs" + (f"; {closed.declined}" if closed.declined else "")
    return [
        make_check(
            check_id,
            value,
            tol,
            meaning="the two-link dynamics with link inertias (arm/link_inertia) give the "
            f"same torques as {name}",
            detail=f"over {n} states; {how}",
        )
        for check_id, name, value, how in (
            (
                CheckId.CROSSCHECK_CLOSED_FORM_RNEA,
                "RNEA",
                closed.vs_rnea,
                "rigid body only: RNEA's armature zeroed, MuJoCo's gravity",
            ),
            (CheckId.CROSSCHECK_CLOSED_FORM_MJ_INVERSE, "mj_inverse", closed.vs_mujoco, off),
        )
    ]
