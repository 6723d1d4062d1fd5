"""Pinocchio adapter: a Pinocchio model from MuJoCo's compiled model, or from a URDF or MJCF
file by Pinocchio's own parsers; RNEA, M, c and G over many states.

Every `pin.rnea` call of the harness is in this module. :func:`from_mujoco` builds the
model from what MuJoCo compiled (the run's RNEA: Pinocchio's algorithm on MuJoCo's
parameters, so no parser quirk can change them); :func:`load` parses the file (the
cross-check's, which compares the two libraries' readings of it). Joints are matched to MuJoCo's
by name where the two libraries may order them differently (:func:`rnea_by_name`); a
URDF `continuous` joint is a Pinocchio joint with two coordinates (cos q, sin q) and
one velocity, and is fed from the angle q.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from validate.arm.closed_form import DynamicsTerms
from validate.arrays import FloatArray
from validate.engines import pinocchio_composite
from validate.engines.native import native_stderr_held
from validate.errors import ValidateError

# The Pinocchio model's type, for annotations outside the engines.
Model = pin.Model


@dataclass(frozen=True)
class Layout:
    """Where a named joint's coordinates sit in Pinocchio's q and v."""

    idx_q: int
    idx_v: int
    nq: int


def load(path: Path, *, fmt: str, compiled: mujoco.MjModel | None = None) -> pin.Model:
    """Builds a Pinocchio model from a URDF ("urdf") or MJCF ("mjcf") file.

    The joints of a body with several (an MJCF's rootx, rootz, rooty), which the MJCF
    parser merges into one composite joint, are split into joints of their own, named
    as MuJoCo names them (:mod:`.pinocchio_composite`), from `compiled` (MuJoCo's model
    of the same file) or, without it, from MuJoCo's compile of `path`.

    The model keeps the gravity Pinocchio gives it: URDF has no gravity and
    `buildModelFromMJCF` ignores `<option gravity>`, so both start at (0, 0, -9.81).
    The cross-check's (which compares the two libraries' readings) and the run's finding
    on Pinocchio's reading of its file; the run's own RNEA is :func:`from_mujoco`'s.

    Raises:
        ValidateError: Pinocchio cannot read the file, or its composite joints do not
            match MuJoCo's joints of one body.
    """
    build = pin.buildModelFromUrdf if fmt == "urdf" else pin.buildModelFromMJCF
    try:
        # urdfdom prints its parse errors to fd 2 as well: the refusal below says them.
        with native_stderr_held(shown_on_error=False):
            model = build(str(path))
    except (RuntimeError, ValueError) as exc:
        raise ValidateError(
            f"Pinocchio cannot read model file {path}: {error_message(exc)}"
        ) from None
    if not pinocchio_composite.has_composite(model):
        return model
    if compiled is None:
        try:
            compiled = mujoco.MjModel.from_xml_path(str(path))
        except ValueError as exc:
            raise ValidateError(
                f"Pinocchio merges joints of one body in model file {path}, and MuJoCo, "
                f"which names them, cannot compile it: {error_message(exc)}"
            ) from None
    return pinocchio_composite.split(model, body_joints(compiled))


def body_joints(mj: mujoco.MjModel) -> dict[str, tuple[str, ...]]:
    """First joint's name -> the names of its body's joints, for each body with several."""
    name = lambda j: mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_JOINT, j) or f"#{j}"  # noqa: E731
    found = {}
    for b in range(mj.nbody):
        first, count = int(mj.body_jntadr[b]), int(mj.body_jntnum[b])
        if count > 1:
            found[name(first)] = tuple(name(j) for j in range(first, first + count))
    return found


def from_mujoco(mj: mujoco.MjModel) -> pin.Model:
    """Pinocchio's model of MuJoCo's compiled model: the same bodies, joints and numbers.

    Each body is placed in its parent by body_pos and body_quat; each hinge is a revolute
    joint about jnt_axis (RX, RY or RZ when the axis is one of the body's), each slide a
    prismatic one, at jnt_pos in the body; MuJoCo turns a joint by qpos - qpos0 (its
    `ref`), so the joint's placement is turned back by qpos0 and q is MuJoCo's qpos. A
    body without joints is welded to its parent's joint, its inertia appended there with
    the composed placement; bodies welded to the world are static and carry nothing.
    Inertias are body_mass at body_ipos with diag(body_inertia) on the axes body_iquat
    turns to; armature is dof_armature; gravity is opt.gravity, zero when MuJoCo's
    gravity is disabled (mjDSBL_GRAVITY). Joints keep MuJoCo's names ("#j" for an unnamed
    one) and order, so q, v and tau are in MuJoCo's qpos, qvel and dof order.

    Raises:
        ValidateError: a free or ball joint (one line; the run takes hinges and slides).
    """
    model = pin.Model()
    name = lambda obj, i: mujoco.mj_id2name(mj, obj, i) or f"#{i}"  # noqa: E731
    # Per body: the Pinocchio joint it moves with and its frame's placement in that joint.
    joint_of, placed = [0] * mj.nbody, [pin.SE3.Identity()] * mj.nbody
    frame_of = [0] * mj.nbody  # the world is Pinocchio's frame 0, the universe
    for b in range(1, mj.nbody):
        parent = int(mj.body_parentid[b])
        jid = joint_of[parent]
        here = placed[parent] * _se3(mj.body_quat[b], mj.body_pos[b])
        for j in range(int(mj.body_jntadr[b]), int(mj.body_jntadr[b] + mj.body_jntnum[b])):
            joint, at = _joint(mj, j)
            jid = model.addJoint(jid, joint, here * at, name(mujoco.mjtObj.mjOBJ_JOINT, j))
            # The body (and its next joint) in this joint's frame: MuJoCo turns a body
            # about each joint's anchor in turn (by qpos - ref, which `at` holds).
            here = pin.SE3(np.eye(3), -np.array(mj.jnt_pos[j], dtype=float))
        joint_of[b], placed[b] = jid, here
        if jid == 0:
            continue  # welded to the world: static, no dynamics
        R = _se3(mj.body_iquat[b], np.zeros(3)).rotation
        inertia = pin.Inertia(
            float(mj.body_mass[b]), mj.body_ipos[b].copy(), R @ np.diag(mj.body_inertia[b]) @ R.T
        )
        model.appendBodyToJoint(jid, inertia, here)
        frame_of[b] = model.addBodyFrame(
            name(mujoco.mjtObj.mjOBJ_BODY, b), jid, here, frame_of[parent]
        )
    model.armature[:] = mj.dof_armature
    off = mj.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_GRAVITY
    model.gravity.linear = np.zeros(3) if off else np.array(mj.opt.gravity, dtype=float)
    return model


def _se3(quat_wxyz: FloatArray, pos: FloatArray) -> pin.SE3:
    """A placement from MuJoCo's (w, x, y, z) quaternion (normalized) and a position."""
    w, x, y, z = (float(c) for c in quat_wxyz)
    rotation = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    return pin.SE3(rotation, np.array(pos, dtype=float))


def _joint(mj: mujoco.MjModel, j: int) -> tuple[pin.JointModel, pin.SE3]:
    """Joint j of MuJoCo as a Pinocchio joint model and its placement in the body frame."""
    kind, axis = int(mj.jnt_type[j]), np.array(mj.jnt_axis[j], dtype=float)
    axis /= np.linalg.norm(axis)
    ref = float(mj.qpos0[mj.jnt_qposadr[j]])
    aligned = [k for k in range(3) if abs(axis[k]) == 1.0]
    if kind == mujoco.mjtJoint.mjJNT_HINGE:
        if aligned and axis[aligned[0]] > 0:
            joint = (pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)[aligned[0]]()
        else:
            joint = pin.JointModelRevoluteUnaligned(axis)
        # Turned back by ref about the axis: Pinocchio's q turns it by qpos - ref too.
        back = pin.SE3(pin.exp3(-ref * axis), np.zeros(3))
    elif kind == mujoco.mjtJoint.mjJNT_SLIDE:
        if aligned and axis[aligned[0]] > 0:
            joint = (pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ)[aligned[0]]()
        else:
            joint = pin.JointModelPrismaticUnaligned(axis)
        back = pin.SE3(np.eye(3), -ref * axis)
    else:
        kind_name = mujoco.mjtJoint(kind).name.removeprefix("mjJNT_").lower()
        raise ValidateError(
            f"joint {mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_JOINT, j) or j!r} is a "
            f"{kind_name} joint; the harness's RNEA takes hinge and slide joints only"
        )
    return joint, pin.SE3(np.eye(3), np.array(mj.jnt_pos[j], dtype=float)) * back


def error_message(exc: Exception) -> str:
    """The one line that says what is wrong, from Pinocchio's multi-line C++ errors."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    if "message:" in lines[:-1]:
        return " ".join(lines[lines.index("message:") + 1 :])
    return lines[0] if lines else type(exc).__name__


def layout(model: pin.Model) -> dict[str, Layout]:
    """Joint name -> its coordinates, for every joint but the universe.

    Raises:
        ValidateError: a joint with more than one degree of freedom.
    """
    found = {}
    for name, joint in zip(list(model.names)[1:], list(model.joints)[1:], strict=True):
        if joint.nv != 1 or joint.nq not in (1, 2):
            raise ValidateError(
                f"Pinocchio reads joint {name!r} as {joint.shortname()} with {joint.nv} "
                "degrees of freedom; the cross-check takes 1-dof joints only"
            )
        found[name] = Layout(idx_q=joint.idx_q, idx_v=joint.idx_v, nq=joint.nq)
    return found


def gravity(model: pin.Model) -> tuple[float, float, float]:
    """The model's gravity vector in [m/s^2]."""
    g = np.asarray(model.gravity.linear, dtype=float)
    return (float(g[0]), float(g[1]), float(g[2]))


def armature(model: pin.Model, names: Sequence[str]) -> FloatArray:
    """Rotor inertia per named joint, in the order of `names`, shape (len(names),)."""
    where = layout(model)
    return np.array([float(model.armature[where[name].idx_v]) for name in names])


def rnea(model: pin.Model, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
    """Joint torques by the recursive Newton-Euler algorithm, in Pinocchio's joint order.

    Args:
        model: A model whose coordinates are its velocities (nq = nv: no continuous joint).
        q, qd, qdd: Joint positions [rad], velocities [rad/s] and accelerations
            [rad/s^2], each shape (n, nv).

    Returns:
        tau in [N*m], shape (n, nv).
    """
    if not (q.shape == qd.shape == qdd.shape) or q.ndim != 2 or q.shape[1] != model.nv:
        raise ValueError(
            f"q, qd, qdd must share shape (n, {model.nv}); got {q.shape}, {qd.shape}, {qdd.shape}"
        )
    data = model.createData()
    return np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(q))])


def rnea_by_name(
    model: pin.Model,
    names: Sequence[str],
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    *,
    zero_armature: bool = False,
    gravity: FloatArray | None = None,
) -> FloatArray:
    """RNEA torques with states and results in the order of `names` (MuJoCo's).

    Args:
        model: From :func:`load`; not changed.
        names: Joint names, one per column of q.
        q, qd, qdd: Joint positions, velocities, accelerations, shape (n, len(names)).
        zero_armature: Evaluate with the rotor inertias set to zero.
        gravity: Evaluate with this gravity vector [m/s^2], shape (3,), instead of the
            model's.

    Returns:
        tau in [N*m] (or [N]), shape (n, len(names)).
    """
    where = layout(model)
    if sorted(where) != sorted(names) or model.nv != len(names):
        raise ValueError(f"names {list(names)} are not Pinocchio's joints {sorted(where)}")
    work = model.copy()
    if zero_armature:
        work.armature[:] = 0.0
    if gravity is not None:
        work.gravity.linear = np.asarray(gravity, dtype=float)
    n = len(q)
    v_index = np.array([where[name].idx_v for name in names])
    # One state per column, as rneaInParallel takes them (Eigen's column-major order).
    pin_q, pin_v, pin_a = np.zeros((work.nq, n)), np.zeros((work.nv, n)), np.zeros((work.nv, n))
    for j, name in enumerate(names):
        spot = where[name]
        if spot.nq == 2:
            pin_q[spot.idx_q], pin_q[spot.idx_q + 1] = np.cos(q[:, j]), np.sin(q[:, j])
        else:
            pin_q[spot.idx_q] = q[:, j]
    pin_v[v_index] = qd.T
    pin_a[v_index] = qdd.T
    # The pool copies the model, so it is built after the edits above. One thread: the
    # states are independent and the result is the same on any number, and RNEA is a few
    # per cent of a cross-check, not worth OpenMP threads spinning beside MuJoCo's loop.
    pool = pin.ModelPool(work, 1)
    tau = np.asarray(pin.rneaInParallel(1, pool, pin_q, pin_v, pin_a))
    # eigenpy returns a matrix of one column as a 1-d array.
    return tau.reshape(work.nv, n)[v_index].T


def dynamics_terms(model: pin.Model, q: FloatArray, qd: FloatArray) -> DynamicsTerms:
    """Mass matrix, velocity terms and gravity by Pinocchio's dedicated algorithms.

    M by `crba` (its upper triangle, mirrored: some versions fill only that), G by
    `computeGeneralizedGravity`, c = `nonLinearEffects` - G (the former includes gravity).

    Args:
        model: A model with nq = nv, e.g. from :func:`load_arm`.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, nv).

    Returns:
        M [kg*m^2] shape (n, nv, nv); c and G [N*m] shape (n, nv).
    """
    if q.shape != qd.shape or q.ndim != 2 or q.shape[1] != model.nv:
        raise ValueError(f"q, qd must share shape (n, {model.nv}); got {q.shape}, {qd.shape}")
    data = model.createData()
    n = len(q)
    mass = np.empty((n, model.nv, model.nv))
    velocity, gravity = np.empty((n, model.nv)), np.empty((n, model.nv))
    for k in range(n):
        upper = np.triu(pin.crba(model, data, q[k]))
        mass[k] = upper + np.triu(upper, 1).T
        gravity[k] = pin.computeGeneralizedGravity(model, data, q[k])
        velocity[k] = pin.nonLinearEffects(model, data, q[k], qd[k]) - gravity[k]
    return DynamicsTerms(mass=mass, velocity=velocity, gravity=gravity)
