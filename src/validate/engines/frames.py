"""Where each library places the robot's frames, for `crosscheck --against` to compare.

At a configuration given by joint angle (name -> q [rad] or [m]): each joint's anchor
(its frame's origin, a point on the axis) and unit axis, and each body frame's origin
and rotation, all in the world frame; the joint limits a file states; and the robot's
size and depth, the scales of the kinematic bounds. MuJoCo's bodies and Pinocchio's BODY
frames are matched by name (a URDF link is a MuJoCo body of the same name unless MuJoCo
fused it into its parent).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from validate.arrays import FloatArray
from validate.engines.pinocchio_model import layout

# A URDF writes "no limit" as +-1e308 (continuous) and Pinocchio's default is
# +-max double: beyond this a number is not a stated limit.
NO_LIMIT = 1e300


@dataclass(frozen=True)
class Frames:
    """One library's frames at one configuration, world frame.

    Attributes:
        anchors: Joint name -> its anchor [m], shape (3,).
        axes: Joint name -> its unit axis, shape (3,).
        bodies: Body name -> (origin [m] shape (3,), rotation shape (3, 3)).
    """

    anchors: dict[str, FloatArray]
    axes: dict[str, FloatArray]
    bodies: dict[str, tuple[FloatArray, FloatArray]]


@dataclass(frozen=True)
class Size:
    """The scales of a robot's kinematics, as one library read it.

    Attributes:
        reach: The longest chain of written offsets from the world [m]: each body's
            offset in its parent, its joint's and its COM's offset in it, summed; every
            lever from a joint to a point below it, and every written offset, is at most this.
        depth: The most frames (bodies, or Pinocchio's joints and fixed links) in one chain
            from the world: how many written placements an error can accumulate over.
    """

    reach: float
    depth: int


def mujoco_frames(model: mujoco.MjModel, q: Mapping[str, float]) -> Frames:
    """MuJoCo's frames with each named joint at q (the others at 0), by mj_kinematics."""
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    name = lambda obj, i: mujoco.mj_id2name(model, obj, i) or f"#{i}"  # noqa: E731
    for j in range(model.njnt):
        data.qpos[int(model.jnt_qposadr[j])] = q.get(name(mujoco.mjtObj.mjOBJ_JOINT, j), 0.0)
    mujoco.mj_kinematics(model, data)
    joints = [name(mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    return Frames(
        anchors={n: data.xanchor[j].copy() for j, n in enumerate(joints)},
        axes={n: data.xaxis[j] / np.linalg.norm(data.xaxis[j]) for j, n in enumerate(joints)},
        bodies={
            name(mujoco.mjtObj.mjOBJ_BODY, b): (data.xpos[b].copy(), data.xmat[b].reshape(3, 3))
            for b in range(1, model.nbody)
        },
    )


def pinocchio_frames(model: pin.Model, q: Mapping[str, float]) -> Frames:
    """Pinocchio's frames with each named joint at q (the others at 0).

    A continuous joint (two coordinates) is fed (cos q, sin q); the axis is the joint's
    Jacobian column, world-aligned (a hinge's angular part, a slide's linear part).
    """
    pin_q = pin.neutral(model)
    for joint, spot in layout(model).items():
        angle = q.get(joint, 0.0)
        if spot.nq == 2:
            pin_q[spot.idx_q], pin_q[spot.idx_q + 1] = np.cos(angle), np.sin(angle)
        else:
            pin_q[spot.idx_q] = angle
    data = model.createData()
    pin.computeJointJacobians(model, data, pin_q)
    pin.updateFramePlacements(model, data)
    anchors, axes = {}, {}
    for i in range(1, model.njoints):
        J = pin.getJointJacobian(model, data, i, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        column = np.asarray(J).reshape(6, model.nv)[:, model.joints[i].idx_v]
        axis = column[3:] if np.linalg.norm(column[3:]) > 0 else column[:3]
        anchors[model.names[i]] = np.asarray(data.oMi[i].translation, dtype=float).copy()
        axes[model.names[i]] = axis / np.linalg.norm(axis)
    bodies = {
        f.name: (np.asarray(data.oMf[k].translation, dtype=float).copy(),
                 np.asarray(data.oMf[k].rotation, dtype=float).copy())
        for k, f in enumerate(model.frames)
        if f.type == pin.FrameType.BODY
    }  # fmt: skip
    return Frames(anchors=anchors, axes=axes, bodies=bodies)


def mujoco_limits(model: mujoco.MjModel) -> dict[str, tuple[float, float]]:
    """Joint name -> (lower, upper) [rad] or [m], for the joints MuJoCo limits."""
    return {
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"#{j}": (
            float(model.jnt_range[j, 0]),
            float(model.jnt_range[j, 1]),
        )
        for j in range(model.njnt)
        if model.jnt_limited[j]
    }


def pinocchio_limits(model: pin.Model) -> dict[str, tuple[float, float]]:
    """Joint name -> (lower, upper), for the one-coordinate joints with finite limits."""
    found = {}
    for joint, spot in layout(model).items():
        if spot.nq != 1:
            continue  # continuous: (cos, sin), no angle limit
        lo = float(model.lowerPositionLimit[spot.idx_q])
        hi = float(model.upperPositionLimit[spot.idx_q])
        if abs(lo) < NO_LIMIT and abs(hi) < NO_LIMIT:
            found[joint] = (lo, hi)
    return found


def mujoco_size(model: mujoco.MjModel) -> Size:
    """The reach and depth of MuJoCo's body tree (world at 0)."""
    reach, depth = np.zeros(model.nbody), np.zeros(model.nbody, dtype=int)
    longest = 0.0
    for b in range(1, model.nbody):
        parent = int(model.body_parentid[b])
        reach[b] = reach[parent] + float(np.linalg.norm(model.body_pos[b]))
        depth[b] = depth[parent] + 1
        joint = [float(np.linalg.norm(model.jnt_pos[j])) for j in range(model.njnt)
                 if model.jnt_bodyid[j] == b]  # fmt: skip
        inner = max([float(np.linalg.norm(model.body_ipos[b])), *joint])
        longest = max(longest, float(reach[b]) + inner)
    return Size(reach=longest, depth=int(depth.max(initial=0)))


def pinocchio_size(model: pin.Model) -> Size:
    """The reach and depth of Pinocchio's tree: its joints, then its frames and inertias."""
    reach, depth = np.zeros(model.njoints), np.zeros(model.njoints, dtype=int)
    longest = 0.0
    for i in range(1, model.njoints):
        parent = int(model.parents[i])
        reach[i] = reach[parent] + float(np.linalg.norm(model.jointPlacements[i].translation))
        depth[i] = depth[parent] + 1
        lever = float(np.linalg.norm(model.inertias[i].lever))
        longest = max(longest, float(reach[i]) + lever)
    for f in model.frames:
        joint = int(f.parentJoint)
        longest = max(longest, float(reach[joint]) + float(np.linalg.norm(f.placement.translation)))
    # Fixed links are frames, not joints: each one more written placement in its chain.
    fixed = [int(f.parentJoint) for f in model.frames if f.type == pin.FrameType.FIXED_JOINT]
    deepest = max([int(depth.max(initial=0)), *(int(depth[j]) + 1 for j in fixed)])
    return Size(reach=longest, depth=deepest)
