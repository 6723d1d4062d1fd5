"""The two-link arm in MuJoCo: load the book's arm, read its parameters and "off" switches.

Built on :mod:`validate.engines.mujoco_model` (any MJCF or URDF): this module adds what
only a planar two-hinge arm has, its l1, l2, m1, m2 and g (:class:`ArmFacts`) and the
inertial parameters of the closed form with link inertias (:func:`planar_two_link`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from validate.arm.link_inertia import PlanarTwoLink
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.engines.mujoco_model import subtree, warning_texts
from validate.errors import ValidateError

SITE_NAME = "end_effector"
# Axes closer than this (1 - cos of the angle between them) count as parallel: round-off
# of unit vectors built from decimal quaternions or rpy angles.
_PARALLEL = 1e-9


def load(path: str | Path) -> mujoco.MjModel:
    """Compiles an MJCF file; refuses anything that is not a two-hinge planar arm.

    Raises:
        ValidateError: unreadable file, compile error, or the wrong structure.
    """
    path = Path(path)
    if not path.exists():
        raise ValidateError(f"model file {path} does not exist; pass --model PATH to an MJCF file")
    if not path.is_file():
        raise ValidateError(f"model file {path} is not a file; pass --model PATH to an MJCF file")
    # Compiling a model MuJoCo finds odd (a singular inertia, say) can warn: caught here,
    # not printed to the terminal and appended to MUJOCO_LOG.TXT in the user's folder.
    with warning_texts():
        try:
            model = mujoco.MjModel.from_xml_path(str(path))
        except (ValueError, OSError) as exc:
            why = " ".join(line.strip() for line in str(exc).splitlines() if line.strip())
            raise ValidateError(
                f"model file {path} does not compile in MuJoCo: {why or type(exc).__name__}"
            ) from None
        _check_structure(model, path)
    return model


def _check_structure(model: mujoco.MjModel, path: Path) -> None:
    def refuse(why: str) -> None:
        raise ValidateError(
            f"model file {path} is not a planar arm of two parallel hinges with an "
            f"'{SITE_NAME}' site: {why}"
        )

    hinge = mujoco.mjtJoint.mjJNT_HINGE
    if model.njnt != 2 or model.nv != 2 or any(model.jnt_type != hinge):
        kinds = ", ".join(mujoco.mjtJoint(int(t)).name.removeprefix("mjJNT_").lower()
                          for t in model.jnt_type)  # fmt: skip
        refuse(f"it has {model.njnt} joints ({kinds or 'none'}), not 2 hinges")
    body1, body2 = (int(b) for b in model.jnt_bodyid)
    if model.body_parentid[body2] != body1:
        refuse("joint 2's body is not a child of joint 1's body")
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE_NAME)
    if site < 0:
        refuse(f"it has no site named '{SITE_NAME}'")
    if model.site_bodyid[site] not in subtree(model, body2):
        refuse(f"site '{SITE_NAME}' does not move with joint 2")
    if model.nu != 2 or any(model.actuator_trntype != mujoco.mjtTrn.mjTRN_JOINT):
        refuse(f"it has {model.nu} actuators, not one joint motor per hinge")
    if sorted(int(j) for j in model.actuator_trnid[:, 0]) != [0, 1]:
        refuse("its actuators do not drive joint 1 and joint 2 once each")
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    axes = data.xaxis
    if np.linalg.norm(np.cross(axes[0], axes[1])) > 1e-9:
        refuse(f"the hinge axes {axes[0].round(6)} and {axes[1].round(6)} are not parallel")


@dataclass(frozen=True)
class ArmFacts:
    """What the compiled model says about the arm, read at q = 0.

    Attributes:
        arm: l1 (joint 1 to joint 2), l2 (joint 2 to the end-effector site), m1 (mass
            moving with joint 1 alone), m2 (mass moving with joint 2), g (-gravity_y).
        gravity: The model's gravity vector in [m/s^2], shape (3,).
        hinge_axes: World joint axes, shape (2, 3).
        m1_offset: Distance of m1's centre of mass from joint 2 in [m].
        m2_offset: Distance of m2's centre of mass from the end-effector site in [m].
        max_inertia: Largest principal inertia of any moving body in [kg*m^2].
        damping, armature, frictionloss, stiffness: Per joint, shape (2,).
        limited: Joint limits active, per joint.
        contact_pairs: Whether contacts are enabled and some geom could collide.
        gear: First gear component per motor, shape (2,).
        gear_extra: Largest |gear[1:6]| over the motors (0 for a plain hinge motor).
        gain: Actuator gain per motor (1 for a plain motor), shape (2,).
        bias: Whether any actuator has a bias (position/velocity servo) term.
        ctrl_limited: Per motor, whether ctrlrange clamps the control.
        force_limited: Per motor, whether forcerange clamps the force.
        fluid: Largest of |density|, |viscosity| (fluid forces act when nonzero).
        base: Position of joint 1 in the world at q = 0 [m], shape (3,).
        zero_angles: Directions of link 1 (joint 1 to joint 2) from +x, and of link 2
            (joint 2 to the site) from link 1, at q = 0 [rad]; the book's angles are 0 there.
        disabled: Names of the disable flags set that change the book's physics (gravity,
            actuation, ...).
        gravcomp: Largest |gravcomp| of a moving body (gravity compensation).
        actuator_dynamics: Whether any actuator has activation dynamics or a non-fixed gain.
        constraints: Equality constraints plus tendons plus explicit contact pairs.
    """

    arm: Arm
    gravity: tuple[float, float, float]
    hinge_axes: tuple[tuple[float, float, float], ...]
    m1_offset: float
    m2_offset: float
    max_inertia: float
    damping: tuple[float, ...]
    armature: tuple[float, ...]
    frictionloss: tuple[float, ...]
    stiffness: tuple[float, ...]
    limited: tuple[bool, ...]
    contact_pairs: bool
    gear: tuple[float, ...]
    gear_extra: float
    gain: tuple[float, ...]
    bias: bool
    ctrl_limited: tuple[bool, ...]
    force_limited: tuple[bool, ...]
    fluid: float
    base: tuple[float, float, float]
    zero_angles: tuple[float, float]
    disabled: tuple[str, ...]
    gravcomp: float
    actuator_dynamics: bool
    constraints: int


def facts(model: mujoco.MjModel) -> ArmFacts:
    """Reads the arm's parameters and the model's "off" switches at q = 0."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    body1, body2 = (int(b) for b in model.jnt_bodyid)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE_NAME)
    joint1, joint2 = data.xanchor[0], data.xanchor[1]
    tip = data.site_xpos[site]
    group2 = subtree(model, body2)
    group1 = subtree(model, body1) - group2
    m1, com1 = _mass_and_com(model, data, group1)
    m2, com2 = _mass_and_com(model, data, group2)
    gravity = tuple(float(x) for x in model.opt.gravity)
    moving = sorted(group1 | group2)
    order = np.argsort(model.actuator_trnid[:, 0])
    contacts_on = not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    can_collide = bool(np.any(model.geom_contype != 0) and np.any(model.geom_conaffinity != 0))
    return ArmFacts(
        arm=Arm(
            l1=float(np.linalg.norm(joint2 - joint1)),
            l2=float(np.linalg.norm(tip - joint2)),
            m1=m1,
            m2=m2,
            g=-gravity[1],
        ),
        gravity=(gravity[0], gravity[1], gravity[2]),
        hinge_axes=tuple((float(a[0]), float(a[1]), float(a[2])) for a in data.xaxis),
        m1_offset=float(np.linalg.norm(com1 - joint2)) if m1 > 0 else 0.0,
        m2_offset=float(np.linalg.norm(com2 - tip)) if m2 > 0 else 0.0,
        max_inertia=float(model.body_inertia[moving].max()),
        damping=tuple(float(x) for x in model.dof_damping),
        armature=tuple(float(x) for x in model.dof_armature),
        frictionloss=tuple(float(x) for x in model.dof_frictionloss),
        stiffness=tuple(float(x) for x in model.jnt_stiffness),
        limited=tuple(bool(x) for x in model.jnt_limited),
        contact_pairs=bool(contacts_on and can_collide),
        gear=tuple(float(x) for x in model.actuator_gear[order, 0]),
        gear_extra=float(np.abs(model.actuator_gear[:, 1:]).max()),
        gain=tuple(float(x) for x in model.actuator_gainprm[order, 0]),
        bias=bool(np.any(model.actuator_biastype != 0)),
        ctrl_limited=tuple(bool(x) for x in model.actuator_ctrllimited[order]),
        force_limited=tuple(bool(x) for x in model.actuator_forcelimited[order]),
        fluid=float(max(abs(model.opt.density), abs(model.opt.viscosity))),
        base=(float(joint1[0]), float(joint1[1]), float(joint1[2])),
        zero_angles=(_direction(joint2 - joint1, None), _direction(tip - joint2, joint2 - joint1)),
        disabled=tuple(flag.name for flag in _PHYSICS_FLAGS if model.opt.disableflags & int(flag)),
        gravcomp=float(np.abs(model.body_gravcomp[moving]).max()),
        actuator_dynamics=bool(
            np.any(model.actuator_dyntype != 0)
            or np.any(model.actuator_gaintype != 0)
            or np.any(model.actuator_gainprm[:, 1:] != 0)
        ),
        constraints=int(model.neq + model.ntendon + model.npair),
    )


# Disable flags that switch off part of the book's physics (the others select solver
# features the arm does not use, or switch off things the book does not have).
_PHYSICS_FLAGS = (
    mujoco.mjtDisableBit.mjDSBL_GRAVITY,
    mujoco.mjtDisableBit.mjDSBL_ACTUATION,
)


def _direction(v: FloatArray, reference: FloatArray | None) -> float:
    """Angle of v in the x-y plane from +x, or from `reference` when given [rad]."""
    angle = float(np.arctan2(v[1], v[0]))
    if reference is not None:
        angle -= float(np.arctan2(reference[1], reference[0]))
    return float(np.angle(np.exp(1j * angle)))


def _mass_and_com(
    model: mujoco.MjModel, data: mujoco.MjData, bodies: set[int]
) -> tuple[float, FloatArray]:
    ids = sorted(bodies)
    masses = model.body_mass[ids]
    total = float(masses.sum())
    if total == 0:
        return 0.0, np.zeros(3)
    return total, (masses[:, None] * data.xipos[ids]).sum(axis=0) / total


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
