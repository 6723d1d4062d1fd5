"""MuJoCo's model of a robot for `track`: the simulated file, with one motor per joint and
a site at the tracked frame.

`track` drives joint torques, so the model is compiled through `mujoco.MjSpec` with the
file's own actuators (if any) removed and one motor per joint added (gear 1, gain 1,
no bias, no control or force range: ctrl is the joint torque, to the bit). A site is
added to the body of the frame's parent joint at the frame's placement in that joint's
frame (from the URDF), so MuJoCo's own forward kinematics says where the frame is.
Neither addition has mass or changes a force; the removed actuators are named.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines import mujoco_model
from validate.errors import ValidateError

SITE = "validate_frame"
MOTOR_PREFIX = "validate_motor_"


@dataclass(frozen=True)
class Simulated:
    """The simulated model and what was changed to drive it.

    Attributes:
        model: The compiled model (motors in MuJoCo's joint order, the frame's site).
        joints: Joint names in MuJoCo's dof order (each 1-dof).
        removed: The names of the file's actuators replaced by the motors.
        warnings: MuJoCo's compile warnings.
    """

    model: mujoco.MjModel
    joints: tuple[str, ...]
    removed: tuple[str, ...]
    warnings: tuple[str, ...]


def load(
    path: Path,
    *,
    text: str | None,
    parent_joint: str,
    placement: tuple[FloatArray, FloatArray],
) -> Simulated:
    """Compiles `path` (or `text` in its place, file paths absolute) for a torque-driven run.

    Args:
        path: The MJCF or URDF file.
        text: Its text with package paths resolved and undecodable meshes dropped, or None.
        parent_joint: The joint the tracked frame rides on (a joint of the file).
        placement: The frame in that joint's frame: position [m] (3,), rotation (3, 3).

    Raises:
        ValidateError: the file does not compile, has a joint of more than one degree of
            freedom, or no joint named `parent_joint`.
    """
    with mujoco_model.warning_texts() as texts:
        try:
            spec = (
                mujoco.MjSpec.from_file(str(path))
                if text is None
                else mujoco.MjSpec.from_string(text)
            )
            removed = tuple(a.name or f"#{k}" for k, a in enumerate(spec.actuators))
            for actuator in list(spec.actuators):
                spec.delete(actuator)
            joint = spec.joint(parent_joint)
            if joint is None:
                raise ValidateError(
                    f"model file {path} has no joint {parent_joint!r}, which moves the tracked "
                    "frame in the URDF: the two files must name their joints alike"
                )
            for j in spec.joints:
                spec.add_actuator(
                    name=f"{MOTOR_PREFIX}{j.name}", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT
                )
            position, rotation = placement
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, np.asarray(rotation, dtype=float).reshape(9))
            joint.parent.add_site(name=SITE, pos=position, quat=quat)
            model = spec.compile()
        except ValueError as exc:
            why = " ".join(line.strip() for line in str(exc).splitlines() if line.strip())
            raise ValidateError(f"model file {path} does not compile in MuJoCo: {why}") from None
    joints = tuple(j.name for j in mujoco_model.joints(model))  # refuses ball and free joints
    return Simulated(model, joints, removed, tuple(texts))


def frames(model: mujoco.MjModel, qpos: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The tracked site's position [m], shape (n, 3), and rotation, (n, 3, 3), by
    `mj_kinematics` at each row of `qpos` (n, nq); NaN rows stay NaN."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE)
    data = mujoco.MjData(model)
    position, rotation = np.full((len(qpos), 3), np.nan), np.full((len(qpos), 3, 3), np.nan)
    for k, q in enumerate(qpos):
        if not np.all(np.isfinite(q)):
            continue
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        position[k] = data.site_xpos[site]
        rotation[k] = data.site_xmat[site].reshape(3, 3)
    return position, rotation
