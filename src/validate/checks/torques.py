"""The torques three ways: (3.14)/(3.21) against RNEA and against MuJoCo's mj_inverse."""

from __future__ import annotations

import numpy as np

from validate.arm.closed_form import TorqueParts
from validate.arrays import FloatArray
from validate.checks import precision, tolerances
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage


def torque_scale(*torques: FloatArray) -> float:
    """The size [N*m] of the numbers a torque computation handles, so of its round-off.

    Args:
        torques: A torque and the parts it is summed from, each of any shape [N*m].

    Returns:
        The largest magnitude among them [N*m].
    """
    return max(float(np.abs(x).max()) for x in torques)


def parts_scale(parts: TorqueParts) -> float:
    """:func:`torque_scale` of the book's torques and their four named parts [N*m]."""
    return torque_scale(
        parts.total, parts.accelerating, parts.centrifugal, parts.coriolis, parts.gravitational
    )


def torque_agreement(
    name: str, reference: FloatArray, other: FloatArray, t: FloatArray, *, tol: Tolerance
) -> Check:
    """Max |reference - other| over all states and both joints.

    Args:
        name: "RNEA" or "mj_inverse".
        reference, other: Torques [N*m], shape (n, 2).
        t: State times [s], shape (n,).
        tol: The bound, :func:`validate.checks.tolerances.torque_tolerance` of the scale.
    """
    value, where = largest_gap(reference, other, t)
    return make_check(
        CheckId.TORQUE_RNEA if name == "RNEA" else CheckId.TORQUE_MJ_INVERSE,
        value,
        tol,
        meaning=f"(3.14)/(3.21) and {name} give the same joint torques on every state",
        detail=where,
    )


def largest_gap(a: FloatArray, b: FloatArray, t: FloatArray) -> tuple[float, str]:
    """max |a - b| [N*m] over states and joints (shape (n, 2) each, t (n,) [s]), and where."""
    diff = np.abs(a - b)
    k, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
    return float(diff[k, j]), f"largest at tau{j + 1}, t = {t[k]:.3f} s, over {len(t)} states"


class TorqueStage(Stage):
    """(3.14)/(3.21) against RNEA and against mj_inverse on every state of the plan."""

    def run(self, evidence: Evidence) -> None:
        return None  # the three torque computations are the evidence itself

    def checks(self, result: None, evidence: Evidence) -> tuple[Check, ...]:
        t = evidence.plan.states.t
        scale = parts_scale(evidence.parts)
        tol = tolerances.torque_tolerance(scale)
        # The engine's inverse dynamics takes its precision's bound (RNEA stays float64).
        engine_tol = precision.torque_tolerance(evidence.engine, scale)
        name = evidence.engine.inverse_name
        return (
            torque_agreement("RNEA", evidence.tau_analytic, evidence.tau_rnea, t, tol=tol),
            torque_agreement(name, evidence.tau_analytic, evidence.tau_mujoco, t, tol=engine_tol),
        )
