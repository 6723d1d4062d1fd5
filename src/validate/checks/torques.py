"""The torques three ways: (3.14)/(3.21) against RNEA and against MuJoCo's mj_inverse."""

from __future__ import annotations

import numpy as np

from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, make_check
from validate.checks.stage import Evidence, Stage


def torque_agreement(name: str, reference: FloatArray, other: FloatArray, t: FloatArray) -> Check:
    """Max |reference - other| over all states and both joints."""
    diff = np.abs(reference - other)
    k, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
    return make_check(
        CheckId.TORQUE_RNEA if name == "RNEA" else CheckId.TORQUE_MJ_INVERSE,
        float(diff[k, j]),
        tolerances.TORQUE_CROSSCHECK,
        meaning=f"(3.14)/(3.21) and {name} give the same joint torques on every state",
        detail=f"largest at tau{j + 1}, t = {t[k]:.3f} s, over {len(t)} states",
    )


class TorqueStage(Stage):
    """(3.14)/(3.21) against RNEA and against mj_inverse on every state of the plan."""

    def run(self, evidence: Evidence) -> None:
        return None  # the three torque computations are the evidence itself

    def checks(self, result: None, evidence: Evidence) -> tuple[Check, ...]:
        t = evidence.plan.states.t
        return (
            torque_agreement("RNEA", evidence.tau_analytic, evidence.tau_rnea, t),
            torque_agreement("mj_inverse", evidence.tau_analytic, evidence.tau_mujoco, t),
        )
