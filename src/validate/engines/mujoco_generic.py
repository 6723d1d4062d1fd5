"""MuJoCo adapter for any model with hinge or slide joints (MJCF or URDF): the cross-check's.

Unlike :mod:`validate.engines.mujoco_engine`, which accepts only the book's arm, this
loads any such model, evaluates `mj_inverse` with chosen effects switched off, and reads
a planar two-link arm's inertial parameters for the closed form of
:mod:`validate.analytic_inertia`.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from validate.analytic_inertia import PlanarTwoLink
from validate.arrays import FloatArray
from validate.engines.mujoco_engine import subtree, warning_texts, warnings
from validate.errors import ValidateError

_D = mujoco.mjtDisableBit
# Effect name -> the disable flag that switches it off in MuJoCo. "armature" is switched
# off by zeroing dof_armature. With both DAMPER and SPRING set MuJoCo also drops gravity
# compensation and fluid forces (its passive forces are off altogether).
DISABLE_FLAGS = {
    "contacts": _D.mjDSBL_CONTACT,
    # Every constraint but contacts (mjDSBL_CONSTRAINT would take contacts along).
    "constraints": _D.mjDSBL_LIMIT | _D.mjDSBL_FRICTIONLOSS | _D.mjDSBL_EQUALITY,
    "damping": _D.mjDSBL_DAMPER,
    "springs": _D.mjDSBL_SPRING,
    "gravity": _D.mjDSBL_GRAVITY,
}
EFFECTS = (*DISABLE_FLAGS, "armature")
_KINDS = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
# Constraint rows of this type and later are contacts (mjtConstraint's order).
_FIRST_CONTACT_ROW = int(mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS)
_PACKAGE = re.compile(r"package://([^/\"']+)/")
# Axes closer than this (1 - cos of the angle between them) count as parallel: round-off
# of unit vectors built from decimal quaternions or rpy angles.
_PARALLEL = 1e-9


@dataclass(frozen=True)
class Joint:
    """One 1-dof joint as MuJoCo compiled it.

    Attributes:
        name: The joint's name (matched against Pinocchio's by name).
        kind: "hinge" or "slide".
        limited: Whether a limit constraint acts.
        range: Limits (lower, upper) in [rad] or [m].
        damping: Viscous damping in [N*m*s/rad] (or [N*s/m]).
        armature: Rotor inertia in [kg*m^2] (or [kg]).
        stiffness: Spring stiffness in [N*m/rad] (or [N/m]).
        frictionloss: Dry friction in [N*m] (or [N]), a constraint in MuJoCo.
    """

    name: str
    kind: str
    limited: bool
    range: tuple[float, float]
    damping: float
    armature: float
    stiffness: float
    frictionloss: float


def load(
    path: Path, *, package_dirs: Iterable[Path] = ()
) -> tuple[mujoco.MjModel, tuple[str, ...]]:
    """Compiles an MJCF or URDF file.

    A URDF's `package://NAME/...` mesh paths are resolved against the folders in
    `package_dirs` that hold a NAME folder (MuJoCo knows no ROS packages).

    Returns:
        (model, warnings): the compiled model; the texts of MuJoCo's compile warnings.

    Raises:
        ValidateError: unreadable file or compile error.
    """
    with warning_texts() as texts:
        try:
            text = path.read_text("utf-8")
            if _PACKAGE.search(text):
                model = mujoco.MjModel.from_xml_string(_resolve_packages(text, package_dirs))
            else:
                model = mujoco.MjModel.from_xml_path(str(path))
        except (ValueError, OSError, UnicodeDecodeError) as exc:
            why = " ".join(line.strip() for line in str(exc).splitlines() if line.strip())
            raise ValidateError(f"model file {path} does not compile in MuJoCo: {why}") from None
    return model, tuple(texts)


def _resolve_packages(text: str, package_dirs: Iterable[Path]) -> str:
    dirs = list(package_dirs)

    def absolute(match: re.Match[str]) -> str:
        for folder in dirs:
            if (folder / match[1]).is_dir():
                return f"{(folder / match[1]).resolve()}/"
        raise ValidateError(
            f"mesh path package://{match[1]}/ names a package found in none of "
            f"{[str(d) for d in dirs]}; give meshes as plain file paths"
        )

    return _PACKAGE.sub(absolute, text)


def joints(model: mujoco.MjModel) -> tuple[Joint, ...]:
    """The model's joints in MuJoCo's dof order.

    Raises:
        ValidateError: a joint that is not a named hinge or slide (free and ball joints
            have quaternion coordinates the cross-check does not sample).
    """
    found = []
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        kind = _KINDS.get(int(model.jnt_type[j]))
        if kind is None or not name:
            raise ValidateError(
                f"joint {j} ({name or 'unnamed'}) is a {mujoco.mjtJoint(model.jnt_type[j]).name}; "
                "the cross-check takes models whose joints are all named hinges or slides"
            )
        dof = int(model.jnt_dofadr[j])
        found.append(
            Joint(
                name=name,
                kind=kind,
                limited=bool(model.jnt_limited[j]),
                range=(float(model.jnt_range[j, 0]), float(model.jnt_range[j, 1])),
                damping=float(model.dof_damping[dof]),
                armature=float(model.dof_armature[dof]),
                stiffness=float(model.jnt_stiffness[j]),
                frictionloss=float(model.dof_frictionloss[dof]),
            )
        )
    return tuple(found)


def gravity(model: mujoco.MjModel) -> tuple[float, float, float]:
    """The model's gravity vector in [m/s^2]."""
    g = model.opt.gravity
    return (float(g[0]), float(g[1]), float(g[2]))


@dataclass(frozen=True)
class Inverse:
    """`mj_inverse` over many states.

    Attributes:
        tau: Generalized forces qfrc_inverse in [N*m] (or [N]), shape (n, nv).
        contact_states: Number of states with at least one contact.
        constraint_states: Number of states with a constraint row other than contacts
            (a limit, friction loss or equality).
        warnings: MuJoCo warnings raised.
    """

    tau: FloatArray
    contact_states: int
    constraint_states: int
    warnings: tuple[str, ...]


def inverse(
    model: mujoco.MjModel,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    *,
    off: Iterable[str] = (),
) -> Inverse:
    """`mj_inverse` at each state, with the named effects switched off (a copy of the model).

    Args:
        model: The compiled model; not changed.
        q, qd, qdd: Joint positions, velocities, accelerations, shape (n, nv).
        off: Names from EFFECTS.
    """
    switched = copy.copy(model)
    for effect in off:
        if effect == "armature":
            switched.dof_armature[:] = 0.0
        else:
            switched.opt.disableflags |= DISABLE_FLAGS[effect]
    data = mujoco.MjData(switched)
    n = len(q)
    tau = np.empty((n, model.nv))
    contact_states = constraint_states = 0
    with warning_texts() as texts:
        for k in range(n):
            data.qpos[:] = q[k]
            data.qvel[:] = qd[k]
            data.qacc[:] = qdd[k]
            mujoco.mj_inverse(switched, data)
            tau[k] = data.qfrc_inverse
            contact_rows = int(np.sum(data.efc_type >= _FIRST_CONTACT_ROW))
            contact_states += data.ncon > 0
            constraint_states += data.nefc - contact_rows > 0
    return Inverse(
        tau=tau,
        contact_states=int(contact_states),
        constraint_states=int(constraint_states),
        warnings=warnings(data, texts),
    )


def planar_two_link(model: mujoco.MjModel) -> PlanarTwoLink | str:
    """The inertial parameters of a planar two-hinge serial arm, read at q = 0.

    The plane is normal to joint 1's axis n; link 1's frame has x from joint 1 to
    joint 2 (projected on the plane) and y = n x x, so positive joint angles turn
    counter-clockwise as in the book. Each link's inertia about the axis through its
    COM sums its bodies' n . I n and their parallel-axis terms.

    Returns:
        The parameters, or a one-line reason why the model is not such an arm.
    """
    hinge = mujoco.mjtJoint.mjJNT_HINGE
    if model.njnt != 2 or model.nv != 2 or any(model.jnt_type != hinge):
        return f"it has {model.nv} degrees of freedom, not two hinges"
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    body1, body2 = (int(b) for b in model.jnt_bodyid)
    link2 = subtree(model, body2)
    if body2 == body1 or body2 not in subtree(model, body1):
        return "joint 2 does not ride on joint 1"
    link1 = subtree(model, body1) - link2
    n = data.xaxis[0] / np.linalg.norm(data.xaxis[0])
    n2 = data.xaxis[1] / np.linalg.norm(data.xaxis[1])
    if 1.0 - float(n @ n2) > _PARALLEL:
        return f"the hinge axes {np.round(n, 6)} and {np.round(n2, 6)} are not parallel and alike"
    p1, p2 = data.xanchor[0], data.xanchor[1]
    arm = (p2 - p1) - ((p2 - p1) @ n) * n
    l1 = float(np.linalg.norm(arm))
    if l1 == 0.0:
        return "joint 2 lies on joint 1's axis (l1 = 0)"
    e1 = arm / l1
    e2 = np.cross(n, e1)
    m1, c1, I1 = _link_inertia(model, data, link1, n)
    m2, c2, I2 = _link_inertia(model, data, link2, n)
    dof = model.jnt_dofadr

    def pair(values: FloatArray) -> tuple[float, float]:
        return (float(values[0]), float(values[1]))

    g = model.opt.gravity
    return PlanarTwoLink(
        l1=l1,
        m1=m1,
        m2=m2,
        a1=(float((c1 - p1) @ e1), float((c1 - p1) @ e2)),
        a2=(float((c2 - p2) @ e1), float((c2 - p2) @ e2)),
        I1=I1,
        I2=I2,
        gravity=(float(g @ e1), float(g @ e2)),
        armature=pair(model.dof_armature[dof]),
        damping=pair(model.dof_damping[dof]),
        stiffness=pair(model.jnt_stiffness),
        spring_ref=pair(model.qpos_spring[model.jnt_qposadr]),
    )


def _link_inertia(
    model: mujoco.MjModel, data: mujoco.MjData, bodies: set[int], n: FloatArray
) -> tuple[float, FloatArray, float]:
    """Mass [kg], COM [m] shape (3,), and inertia about the axis n through the COM [kg*m^2]."""
    ids = sorted(bodies)
    masses = model.body_mass[ids]
    total = float(masses.sum())
    if total == 0.0:
        return 0.0, data.xanchor[0].copy(), 0.0
    com = (masses[:, None] * data.xipos[ids]).sum(axis=0) / total
    inertia = 0.0
    for b, m in zip(ids, masses, strict=True):
        R = data.ximat[b].reshape(3, 3)  # principal axes of body b in the world frame
        axial = float(n @ R @ np.diag(model.body_inertia[b]) @ R.T @ n)
        offset = data.xipos[b] - com
        radial = offset - (offset @ n) * n
        inertia += axial + float(m) * float(radial @ radial)
    return total, com, inertia
