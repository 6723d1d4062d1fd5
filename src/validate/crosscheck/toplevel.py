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

import mujoco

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


def _name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, obj, i) or f"#{i}"


def find(
    model: mujoco.MjModel, mujoco_names: tuple[str, ...], pin_names: tuple[str, ...], path: Path
) -> Dropped | None:
    """What Pinocchio dropped of `path`, when its joints are those of MuJoCo's first
    top-level body exactly; None when the file has one top-level body, or the two
    readings differ otherwise (left to the caller's refusal).

    Raises:
        ValidateError: the first top-level body has no joint, so Pinocchio's reading has
            none to compare.
    """
    body = mujoco.mjtObj.mjOBJ_BODY
    top = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if len(top) < 2:
        return None
    root = [int(model.body_rootid[int(model.jnt_bodyid[j])]) for j in range(model.njnt)]
    first = [n for n, r in zip(mujoco_names, root, strict=True) if r == top[0]]
    if sorted(first) != sorted(pin_names):
        return None
    others = tuple(_name(model, body, b) for b in top[1:])
    if not first:
        raise ValidateError(
            f"{CAUSE}: in model file {path} that is '{_name(model, body, top[0])}', which has "
            f"no joint, so Pinocchio reads no joint to compare (MuJoCo reads "
            f"{', '.join(mujoco_names)} on {', '.join(others)}); put the robot's body first "
            "in <worldbody>"
        )
    dropped = tuple(n for n, r in zip(mujoco_names, root, strict=True) if r != top[0])
    return Dropped(first=_name(model, body, top[0]), bodies=others, joints=dropped)
