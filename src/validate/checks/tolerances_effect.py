"""The bounds of the model audit by effect (checks/audit.py): how much force a setting may
add on the task, and how far MuJoCo's forward dynamics may be from the identified arm's,
before the model is not the book's arm there."""

from __future__ import annotations

from validate.checks.check import Tolerance

# The audit by effect (checks/audit.py): a setting of the model, or MuJoCo's forward
# dynamics as a whole, is judged by the joint force it changes over the task's states,
# relative to the task's torque scale (the largest torque or torque part), at the
# identification check's 1e-9 for the same reasons: round-off of either side is ~1e-15 of
# the scale, pseudo-inertias the point-mass limit admits add at most 1e-11 of it per body,
# and a setting that acts on the task by 1e-9 of its torques changes the motion by about
# 1e-9 of itself, a thousandth of the tracking tolerance's 1e-6 per metre of path.
EFFECT_RTOL = 1e-9


def effect_tolerance(torque_scale: float) -> Tolerance:
    """The bound [N*m] under which a setting does nothing on a task whose torques and
    torque parts reach `torque_scale` [N*m]."""
    return Tolerance(
        EFFECT_RTOL * torque_scale,
        "N*m",
        f"{EFFECT_RTOL:g} of the task's largest torque or torque part ({torque_scale:.4g} "
        "N*m): float64 round-off of either side is ~1e-15 of it and pseudo-inertias add at "
        "most 1e-11 of it a body; a setting acting by more than this moves the arm",
    )


FORWARD_DYNAMICS = Tolerance(
    EFFECT_RTOL,
    "relative",
    "MuJoCo's qacc for the task's torques, through the identified arm's M, c and G "
    "(M qacc + c + G - tau), relative to the task's largest torque or torque part: "
    f"{EFFECT_RTOL:g}, the identification check's bound and for its reasons (round-off "
    "~1e-15 of the scale; pseudo-inertias at most 1e-11 of it a body)",
)
