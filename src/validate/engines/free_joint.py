"""MuJoCo's free joint and Pinocchio's free flyer: the exact map between their states and forces.

MuJoCo's free joint has qpos = (x, y, z, qw, qx, qy, qz), the body's pose in the world,
and qvel = (v, w): v the velocity of the body's origin in the WORLD frame, w the
angular velocity in the BODY frame; qacc is the time derivative of qvel. Pinocchio's
free flyer has q = (x, y, z, qx, qy, qz, qw) and v = (v_local, w), both in the body
(joint) frame, and its acceleration is the derivative of that local twist. With R the
body's rotation (world from body):

    v_pin = (R^T v, w)
    a_pin = (R^T a - w x (R^T v), dw/dt)      since d/dt (R^T v) = R^T a - [w]x R^T v
    tau_mj = (R f_pin, n_pin)                 power: tau_mj . qvel = tau_pin . v_pin

Pinocchio's MJCF parser places a free flyer at a constant placement of its own; the
cross-check rebases it on the world (:func:`validate.engines.pinocchio_model.load`), a
relabelling of SE(3) that changes no dynamics, so that q's pose is MuJoCo's qpos.
tests/test_crosscheck_free.py checks the map against mj_inverse and RNEA.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from validate.arrays import FloatArray

FREE = int(mujoco.mjtJoint.mjJNT_FREE)


def rotations(quat_wxyz: FloatArray) -> FloatArray:
    """World-from-body rotation matrices of (w, x, y, z) quaternions (normalized), (n, 3, 3)."""
    w, x, y, z = (np.asarray(quat_wxyz, dtype=float) / _norms(quat_wxyz)).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def _norms(quat: FloatArray) -> FloatArray:
    return np.linalg.norm(np.asarray(quat, dtype=float), axis=1, keepdims=True)


def to_pinocchio(
    qpos: FloatArray, qvel: FloatArray, qacc: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """MuJoCo's free-joint states (n, 7), (n, 6), (n, 6) as Pinocchio's free flyer's."""
    qpos, qvel, qacc = (np.asarray(x, dtype=float) for x in (qpos, qvel, qacc))
    R = rotations(qpos[:, 3:7])
    quat = qpos[:, 3:7] / _norms(qpos[:, 3:7])
    q = np.concatenate([qpos[:, :3], quat[:, 1:], quat[:, :1]], axis=1)
    omega = qvel[:, 3:]
    local = np.einsum("nji,nj->ni", R, qvel[:, :3])  # R^T v
    accel = np.einsum("nji,nj->ni", R, qacc[:, :3]) - np.cross(omega, local)
    return q, np.concatenate([local, omega], axis=1), np.concatenate([accel, qacc[:, 3:]], 1)


def force_to_mujoco(qpos: FloatArray, tau_pin: FloatArray) -> FloatArray:
    """Pinocchio's free-flyer generalized force (n, 6) as MuJoCo's: (R f, n)."""
    R = rotations(np.asarray(qpos, dtype=float)[:, 3:7])
    tau_pin = np.asarray(tau_pin, dtype=float)
    return np.concatenate([np.einsum("nij,nj->ni", R, tau_pin[:, :3]), tau_pin[:, 3:]], axis=1)


def coordinates(
    model: mujoco.MjModel, names: Sequence[str]
) -> tuple[list[int], list[int], tuple[str, ...]]:
    """The named joints' qpos columns, dof columns, and each dof column's joint name."""
    q_cols: list[int] = []
    v_cols: list[int] = []
    labels: list[str] = []
    for name in names:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0 and name.startswith("#") and name[1:].isdigit():  # unnamed: "#j"
            j = int(name[1:]) if int(name[1:]) < model.njnt else -1
        if j < 0:
            raise ValueError(f"MuJoCo's model has no joint {name!r}")
        free = int(model.jnt_type[j]) == FREE
        nq, nv = (7, 6) if free else (1, 1)
        q_cols += range(int(model.jnt_qposadr[j]), int(model.jnt_qposadr[j]) + nq)
        v_cols += range(int(model.jnt_dofadr[j]), int(model.jnt_dofadr[j]) + nv)
        labels += [name] * nv
    return q_cols, v_cols, tuple(labels)
