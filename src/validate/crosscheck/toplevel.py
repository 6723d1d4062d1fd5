"""What Pinocchio's MJCF parser leaves out of a file MuJoCo reads whole.

`pin.buildModelFromMJCF` (Pinocchio 4.1) reads only the first body of `<worldbody>` and
its subtree: the other top-level bodies (dm_control's ball_in_cup, finger, manipulator,
stacker) are not in its model. Both libraries load the file, so it is not refused: the
joints both read are cross-checked as any file's, and what Pinocchio dropped is a finding
of its reading. Top-level bodies without joints are welded to the world and move no
joint torque (their contacts are MuJoCo's, removed by the attribution): a note. Joints
Pinocchio dropped are a difference of the two readings: the rigid-body check fails with
MuJoCo's rigid-body torque on them, which Pinocchio's model has no joint to produce.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from validate.engines import pinocchio_mjcf
from validate.errors import ValidateError

CAUSE = "Pinocchio's MJCF parser reads only the first top-level body"


@dataclass(frozen=True)
class Dropped:
    """The top-level bodies after the first, which Pinocchio's MJCF parser does not read.

    Attributes:
        first: The top-level body Pinocchio reads.
        bodies: The other top-level bodies (their subtrees dropped with them).
        joints: MuJoCo's joints on them, in MuJoCo's order.
        torque: MuJoCo's largest rigid-body torque on those joints over the states, with
            every effect removed [N*m] (0 without joints; set by the cross-check).
    """

    first: str
    bodies: tuple[str, ...]
    joints: tuple[str, ...]
    torque: float = 0.0

    def line(self) -> str:
        """What was dropped and what it means for the comparison, in one line."""
        head = f"{CAUSE} ('{self.first}'): it drops {', '.join(map(repr, self.bodies))}"
        if not self.joints:
            return (
                f"{head}, without joints: welded to the world, they move no joint torque "
                "(contacts with them are MuJoCo's, removed by the attribution)"
            )
        return (
            f"{head} with joint{'s' if len(self.joints) > 1 else ''} "
            f"{', '.join(self.joints)}, on which MuJoCo's rigid-body torques reach "
            f"{self.torque:.3g} N*m and Pinocchio's model has no joint; the joints both "
            "read are compared"
        )


def find(
    model: Any, mujoco_names: tuple[str, ...], pin_names: tuple[str, ...], path: Path
) -> Dropped | None:
    """What Pinocchio dropped of `path` (MuJoCo's compiled `model`), when its joints are
    those of MuJoCo's first top-level body exactly; None when the file has one top-level
    body, or the two readings differ otherwise (left to the caller's refusal).

    Raises:
        ValidateError: the first top-level body has no joint, so Pinocchio's reading has
            none to compare.
    """
    top = pinocchio_mjcf.top_level(model)
    if len(top) < 2:
        return None
    (first, joints), others = top[0], top[1:]
    if sorted(joints) != sorted(pin_names):
        return None
    if not joints:
        raise ValidateError(
            f"{CAUSE}: in model file {path} that is '{first}', which has no joint, so "
            f"Pinocchio reads no joint to compare (MuJoCo reads {', '.join(mujoco_names)} on "
            f"{', '.join(name for name, _ in others)}); put the robot's body first in "
            "<worldbody>"
        )
    dropped = tuple(n for n in mujoco_names if n not in joints)
    return Dropped(first=first, bodies=tuple(name for name, _ in others), joints=dropped)
