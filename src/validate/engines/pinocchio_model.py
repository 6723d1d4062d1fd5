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
from validate.engines import free_joint, pinocchio_composite
from validate.engines.native import native_stderr_held
from validate.errors import ValidateError

# The Pinocchio model's type, for annotations outside the engines.
Model = pin.Model
FREE_FLYER = "JointModelFreeFlyer"


@dataclass(frozen=True)
class Layout:
    """Where a named joint's coordinates sit in Pinocchio's q and v (nv 6: a free flyer)."""

    idx_q: int
    idx_v: int
    nq: int
    nv: int = 1


def load(path: Path, *, fmt: str, compiled: mujoco.MjModel | None = None) -> pin.Model:
    """Builds a Pinocchio model from a URDF ("urdf") or MJCF ("mjcf") file.

    The joints of a body with several (an MJCF's rootx, rootz, rooty), which the MJCF
    parser merges into one composite joint, are split into joints of their own, named
    as MuJoCo names them (:mod:`.pinocchio_composite`), from `compiled` (MuJoCo's model
    of the same file) or, without it, from MuJoCo's compile of `path`. With `compiled`
    (or a composite), the joints MuJoCo leaves unnamed get MuJoCo's harness names ("#j"),
    in place of the parser's own; free flyers are placed on the world as MuJoCo's are.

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
    _rebase_free_flyers(model)
    if compiled is not None and fmt == "mjcf":
        pinocchio_composite.name_unnamed(model, _mujoco_names(compiled))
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
        pinocchio_composite.name_unnamed(model, _mujoco_names(compiled))
    return pinocchio_composite.split(model, body_joints(compiled))


def _mujoco_names(mj: mujoco.MjModel) -> list[str | None]:
    return [mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_JOINT, j) or None for j in range(mj.njnt)]


def _rebase_free_flyers(model: pin.Model) -> None:
    """Places every free flyer on the world at the identity, as MuJoCo's free joint is.

    The MJCF parser places a free flyer at a constant placement M0 of its own (not the
    body's pos); MuJoCo's free-joint qpos is the body's pose in the world. The free
    flyer's configuration space is SE(3), so M0 * M(q) = M(q') relabels q and changes
    no dynamics (the velocities are in the body frame either way): with M0 = identity,
    q's pose is MuJoCo's qpos (:mod:`.free_joint`), and the frames compare at equal q.
    """
    for i in range(1, model.njoints):
        if model.joints[i].shortname() == FREE_FLYER and int(model.parents[i]) == 0:
            model.jointPlacements[i] = pin.SE3.Identity()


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
        ValidateError: a joint with more than one degree of freedom, but a free flyer.
    """
    found = {}
    for name, joint in zip(list(model.names)[1:], list(model.joints)[1:], strict=True):
        free = joint.shortname() == FREE_FLYER
        if not free and (joint.nv != 1 or joint.nq not in (1, 2)):
            raise ValidateError(
                f"Pinocchio reads joint {name!r} as {joint.shortname()} with {joint.nv} "
                "degrees of freedom; the cross-check takes 1-dof joints and free flyers only"
            )
        found[name] = Layout(idx_q=joint.idx_q, idx_v=joint.idx_v, nq=joint.nq, nv=joint.nv)
    return found


def gravity(model: pin.Model) -> tuple[float, float, float]:
    """The model's gravity vector in [m/s^2]."""
    g = np.asarray(model.gravity.linear, dtype=float)
    return (float(g[0]), float(g[1]), float(g[2]))


def armature(model: pin.Model, names: Sequence[str]) -> FloatArray:
    """Rotor inertia per dof of the named joints, in the order of `names` (6 a free flyer)."""
    where = layout(model)
    dofs = [v for n in names for v in range(where[n].idx_v, where[n].idx_v + where[n].nv)]
    return np.array([float(model.armature[v]) for v in dofs])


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
    """RNEA torques with states and results in the order of `names`, in MuJoCo's terms.

    Args:
        model: From :func:`load`; not changed.
        names: Joint names, in the order of the columns of q, qd, qdd.
        q: Joint positions, MuJoCo's qpos of each named joint in turn: 1 column a hinge or
            slide, 7 a free joint (x, y, z, qw, qx, qy, qz); shape (n, columns).
        qd, qdd: MuJoCo's qvel and qacc of each in turn (6 columns a free joint: world
            linear, body angular); shape (n, dofs).
        zero_armature: Evaluate with the rotor inertias set to zero.
        gravity: Evaluate with this gravity vector [m/s^2], shape (3,), instead of the
            model's.

    Returns:
        MuJoCo's generalized forces qfrc in [N*m] (or [N]), shape (n, dofs): a free
        joint's force in the world frame, its torque in the body's (:mod:`.free_joint`).
    """
    where = layout(model)
    if sorted(where) != sorted(names) or model.nv != sum(where[n].nv for n in names):
        raise ValueError(f"names {list(names)} are not Pinocchio's joints {sorted(where)}")
    n = len(q)
    widths = [(7 if where[name].nv == 6 else 1, where[name].nv) for name in names]
    if q.shape != (n, sum(w for w, _ in widths)) or not qd.shape == qdd.shape == (n, model.nv):
        raise ValueError(f"q, qd, qdd of {names}: shapes {q.shape}, {qd.shape}, {qdd.shape}")
    work = model.copy()
    if zero_armature:
        work.armature[:] = 0.0
    if gravity is not None:
        work.gravity.linear = np.asarray(gravity, dtype=float)
    # One state per column, as rneaInParallel takes them (Eigen's column-major order).
    pin_q, pin_v, pin_a = np.zeros((work.nq, n)), np.zeros((work.nv, n)), np.zeros((work.nv, n))
    v_index: list[int] = []
    free: list[tuple[int, FloatArray]] = []  # (first dof column, MuJoCo's qpos) per free joint
    iq = iv = 0
    for name, (nq, nv) in zip(names, widths, strict=True):
        spot = where[name]
        v_index += range(spot.idx_v, spot.idx_v + nv)
        if nv == 6:
            qpos = q[:, iq : iq + 7]
            states = free_joint.to_pinocchio(qpos, qd[:, iv : iv + 6], qdd[:, iv : iv + 6])
            for x, pin_x, width in zip(states, (pin_q, pin_v, pin_a), (7, 6, 6), strict=True):
                first = spot.idx_q if width == 7 else spot.idx_v
                pin_x[first : first + width] = x.T
            free.append((iv, qpos))
        else:
            if spot.nq == 2:
                pin_q[spot.idx_q], pin_q[spot.idx_q + 1] = np.cos(q[:, iq]), np.sin(q[:, iq])
            else:
                pin_q[spot.idx_q] = q[:, iq]
            pin_v[spot.idx_v], pin_a[spot.idx_v] = qd[:, iv], qdd[:, iv]
        iq, iv = iq + nq, iv + nv
    # The pool copies the model, so it is built after the edits above. One thread: the
    # states are independent and the result is the same on any number, and RNEA is a few
    # per cent of a cross-check, not worth OpenMP threads spinning beside MuJoCo's loop.
    pool = pin.ModelPool(work, 1)
    tau = np.asarray(pin.rneaInParallel(1, pool, pin_q, pin_v, pin_a))
    # eigenpy returns a matrix of one column as a 1-d array.
    tau = tau.reshape(work.nv, n)[v_index].T
    for iv, qpos in free:
        tau[:, iv : iv + 6] = free_joint.force_to_mujoco(qpos, tau[:, iv : iv + 6])
    return tau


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
