"""Checks: a value, a tolerance, a unit, a verdict, and why the tolerance is what it is.

Every check has an identity in :class:`CheckId` (or a family function such as
:func:`convergence_order_id`): producers, figures, `validate.testing` and tests name
checks through these, never by typing the string again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum


class CheckId(StrEnum):
    """The name of every check that has one fixed name; the value is what the JSON holds."""

    ARM_PARAMETERS = "model audit: arm parameters"
    ASSUMPTIONS = "model audit: book assumptions"
    IDENTIFICATION = "model audit: identified arm is MuJoCo's (M, G)"
    FORWARD_DYNAMICS = "model audit: MuJoCo's forward dynamics over the task"
    TORQUE_RNEA = "torque: analytic vs RNEA"
    TORQUE_MJ_INVERSE = "torque: analytic vs mj_inverse"
    TRACKING = "tracking: max end-effector error"
    TRACKING_ORIENTATION = "tracking: max orientation error of the frame"
    TRACKING_ORDER = "solution verification: tracking order"
    TRACKING_VANISHES = "solution verification: tracking error vanishes as dt -> 0"
    ENERGY_ORDER = "solution verification: energy order"
    ENERGY_VANISHES = "solution verification: energy residuals vanish as dt -> 0"
    WARNINGS = "MuJoCo warnings"
    STABLE = "simulation: stable"
    TERM_MASS = "term: mass matrix"
    TERM_VELOCITY = "term: velocity terms"
    TERM_GRAVITY = "term: gravity"
    TERM_PASSIVE = "term: passive forces"
    ROUND_TRIP = "round trip: mj_forward -> mj_inverse"
    BOOK_EQUATIONS = "book equations: printed or corrected vs RNEA"
    BOOK_EQUATIONS_MISPRINTS = "book equations: misprints found as expected"
    ENERGY_MUJOCO = "energy: work vs MuJoCo's energy"
    ENERGY_POINT_MASS = "energy: work vs point-mass energy"
    ENERGY_PINOCCHIO = "energy: work vs Pinocchio's energy of the URDF"
    TRACK_TORQUE_CRBA = "torque: RNEA vs CRBA q'' + nonLinearEffects"
    TRACK_TORQUE_MJ_INVERSE = "torque: RNEA vs mj_inverse of the simulated model"
    CONTINUOUS_TIME = "convergence: continuous-time runs at 1 ms"
    CROSSCHECK_RIGID_BODY = "crosscheck: rigid-body dynamics after attribution"
    CROSSCHECK_CLOSED_FORM_RNEA = "crosscheck: closed form vs RNEA"
    CROSSCHECK_CLOSED_FORM_MJ_INVERSE = "crosscheck: closed form vs mj_inverse"
    CROSSCHECK_KINEMATICS = "crosscheck: the two files' kinematics and inertias"
    ENGINES_INVERSE = "engines: mjw.inverse vs mj_inverse"
    ENGINES_THETA = "engines: joint angles, Warp vs C at the same dt"
    ENGINES_EE = "engines: end effector, Warp vs C at the same dt"
    ENGINES_ORDER = "engines: Warp's order above its float32 floor"


def convergence_order_id(label: str) -> str:
    """The order check of the convergence variant labelled `label`."""
    return f"convergence order: {label}"


# The family of cross-check names "mj_inverse vs RNEA as loaded / with ... removed as
# the attribution removes it" (e.g. "with damping off, gravity aligned").
CROSSCHECK_ALLOWED_PREFIX = "crosscheck: mj_inverse vs RNEA"


def crosscheck_allowed_id(removed: str) -> str:
    """The cross-check of the two libraries with only the allowed effects removed.

    Args:
        removed: What removing them does, in the attribution's words
            (`validate.crosscheck.attribution.removed(allow)`, e.g. "damping off, gravity
            aligned": gravity is aligned, armature zeroed, the rest switched off), or
            "nothing" for the check as loaded.
    """
    what = "as loaded" if removed == "nothing" else f"with {removed}"
    return f"{CROSSCHECK_ALLOWED_PREFIX} {what}"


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
        cause: On failure, the likely cause in a few words ("" when none is known).
        rerun: On failure, the command-line options that would most likely make it pass
            (e.g. "--integrator rk4"), "" when no one change is known; the page's banner
            offers the run's command with them.
    """

    name: str
    value: float
    tolerance: float
    unit: str
    passed: bool
    meaning: str
    detail: str
    reason: str
    cause: str = ""
    rerun: str = ""


def make_check(
    name: str,
    value: float,
    tol: Tolerance,
    *,
    meaning: str,
    detail: str,
    cause: str = "",
    rerun: str = "",
) -> Check:
    """A check that passes when `value` is finite and at most `tol.value`; `cause` and
    `rerun` (see :class:`Check`) are kept on failure only."""
    value = float(value)
    passed = bool(math.isfinite(value) and value <= tol.value)
    return Check(
        name=str(name),
        value=value,
        tolerance=tol.value,
        unit=tol.unit,
        passed=passed,
        meaning=meaning,
        detail=detail,
        reason=tol.reason,
        cause="" if passed else cause,
        rerun="" if passed else rerun,
    )


def find(checks: tuple[Check, ...], name: str) -> Check:
    """The check called `name`.

    Raises:
        LookupError: when no check has that name (a renamed or dropped check).
    """
    for c in checks:
        if c.name == name:
            return c
    raise LookupError(f"no check named {name!r} among {[c.name for c in checks]}")
