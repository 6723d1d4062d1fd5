"""The two-link arm in MuJoCo: load the book's arm, identify it by its physics, drive it.

Built on :mod:`validate.engines.mujoco_model` (any MJCF or URDF): this module adds what
only a planar two-hinge arm has, its l1, l2, m1, m2 and g (:class:`ArmFacts`), the
per-actuator controls of per-joint torques (:func:`controls`) and the inertial
parameters of the closed form with link inertias (:func:`planar_two_link`).

The arm is identified by where its masses sit, never by how the file groups its bodies:
joint 1 is the hinge nearer the base in the kinematic tree (MuJoCo numbers joints in tree
order, parents first, whatever order a file lists them in), m1 is the mass whose centre
lies on joint 2's axis, m2 the mass at the end-effector site, whichever bodies carry them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from validate.arm.link_inertia import PlanarTwoLink
from validate.arm.params import Arm, BodyMass
from validate.arrays import FloatArray
from validate.engines.mujoco_model import warning_texts
from validate.errors import ValidateError

SITE_NAME = "end_effector"
# Axes closer than this (1 - cos of the angle between them) count as parallel: round-off
# of unit vectors built from decimal quaternions or rpy angles.
_PARALLEL = 1e-9


def subtree(model: mujoco.MjModel, root: int) -> set[int]:
    """Body `root` and every body below it (MuJoCo numbers bodies parents first)."""
    bodies = {root}
    for b in range(root + 1, model.nbody):
        if model.body_parentid[b] in bodies:
            bodies.add(b)
    return bodies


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
    # Welded bodies between the two joints are part of link 1 (compiled joint 0 is always
    # the one nearer the base: MuJoCo numbers bodies parents first).
    if body2 == body1 or body2 not in subtree(model, body1):
        refuse("joint 2 does not ride on joint 1 (both hinges on one body, or side by side)")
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
        arm: l1 (joint 1 to joint 2), l2 (joint 2 to the end-effector site), both in the
            plane of motion; m1 (every mass centred on joint 2's axis, on either link), m2
            (every mass at the end-effector site); g (-gravity_y).
        masses: Every moving body with a mass or an inertia, where it counts (BodyMass).
        gravity: The model's gravity vector in [m/s^2], shape (3,).
        hinge_axes: World joint axes, shape (2, 3).
        damping, armature, frictionloss, stiffness: Per joint, shape (2,).
        limited: Joint limits active, per joint.
        contact_pairs: Whether contacts are enabled and some geom could collide.
        gear: First gear component per motor, in joint order, shape (2,).
        gear_extra: Largest |gear[1:6]| over the motors (0 for a plain hinge motor).
        gain: Actuator gain per motor (1 for a plain motor), in joint order, shape (2,).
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
        motor_settings: Other settings that can change what a motor applies
            (actuatorfrcrange, disabled actuator groups, delay), one clause each.
    """

    arm: Arm
    masses: tuple[BodyMass, ...]
    gravity: tuple[float, float, float]
    hinge_axes: tuple[tuple[float, float, float], ...]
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
    motor_settings: tuple[str, ...]


def facts(model: mujoco.MjModel) -> ArmFacts:
    """Identifies the arm's parameters and reads the model's "off" switches at q = 0.

    At the book's theta = 0, which is qpos = 0 (the harness commands qpos = theta), not at
    the file's reference pose qpos0: a joint `ref` moves qpos0, not the book's zero.
    """
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    body1, body2 = (int(b) for b in model.jnt_bodyid)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE_NAME)
    joint1, joint2 = data.xanchor[0], data.xanchor[1]
    tip = data.site_xpos[site]
    n = data.xaxis[0] / np.linalg.norm(data.xaxis[0])
    masses = _body_masses(model, data, body1, body2, n, {
        "joint 1": joint1, "joint 2": joint2, "end effector": tip,
    })  # fmt: skip
    gravity = tuple(float(x) for x in model.opt.gravity)
    moving = sorted(subtree(model, body1))
    order = np.argsort(model.actuator_trnid[:, 0])
    contacts_on = not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    can_collide = bool(np.any(model.geom_contype != 0) and np.any(model.geom_conaffinity != 0))
    return ArmFacts(
        arm=Arm(
            l1=float(np.linalg.norm(_in_plane(joint2 - joint1, n))),
            l2=float(np.linalg.norm(_in_plane(tip - joint2, n))),
            m1=float(sum(b.mass for b in masses if b.at == "joint 2")),
            m2=float(sum(b.mass for b in masses if b.at == "end effector")),
            g=-gravity[1],
        ),
        masses=masses,
        gravity=(gravity[0], gravity[1], gravity[2]),
        hinge_axes=tuple((float(a[0]), float(a[1]), float(a[2])) for a in data.xaxis),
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
        motor_settings=_motor_settings(model),
    )


def _motor_settings(model: mujoco.MjModel) -> tuple[str, ...]:
    """MuJoCo's settings beyond gear, gain, bias, ranges and dynamics that can change what
    a motor applies, one clause each: the audit names them when the motors are off."""
    found = []
    for j in range(model.njnt):
        if model.jnt_actfrclimited[j]:
            low, high = model.jnt_actfrcrange[j]
            found.append(f"joint {j + 1} actuatorfrcrange [{low:g}, {high:g}] N*m")
    for a in range(model.nu):
        if model.opt.disableactuator & (1 << int(model.actuator_group[a])):
            found.append(f"actuator {a + 1}'s group {int(model.actuator_group[a])} is disabled")
        delay = float(getattr(model, "actuator_delay", np.zeros(model.nu))[a])
        if delay > 0:
            found.append(f"actuator {a + 1} delays its control by {delay:g} s")
    return tuple(found)


def _body_masses(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    body1: int,
    body2: int,
    n: FloatArray,
    points: dict[str, FloatArray],
) -> tuple[BodyMass, ...]:
    """Each moving body's mass at the nearest point of the book's arm it can stand for.

    A mass on link 2 can be m1 (on joint 2's axis it turns with link 2 but moves as link
    1's tip) or m2; a mass on link 1 can be m1 or sit on joint 1's axis, where it never
    moves. Distances are in the plane normal to the hinge axis n (unit, shape (3,)): a
    mass displaced along the axis moves and weighs the same.
    """
    link2 = subtree(model, body2)
    found = []
    for b in sorted(subtree(model, body1)):
        mass, inertia = float(model.body_mass[b]), float(model.body_inertia[b].max())
        if mass == 0.0 and inertia == 0.0:
            continue
        joint = 2 if b in link2 else 1
        candidates = ("joint 2", "end effector") if joint == 2 else ("joint 1", "joint 2")
        offsets = {at: float(np.linalg.norm(_in_plane(data.xipos[b] - points[at], n)))
                   for at in candidates}  # fmt: skip
        at = min(candidates, key=lambda c: offsets[c])
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body {b}"
        found.append(BodyMass(name, mass, joint, at, offsets[at], inertia))
    return tuple(found)


def _in_plane(v: FloatArray, n: FloatArray) -> FloatArray:
    """v without its component along the unit hinge axis n: what the arm's motion sees."""
    return v - (v @ n) * n


def controls(model: mujoco.MjModel, tau: FloatArray) -> FloatArray:
    """Per-joint torques as the model's per-actuator controls.

    The one place where torques meet actuators: column a of the result is the torque of
    the joint that actuator a transmits to (`actuator_trnid`), whatever order the file
    lists its motors in. Gear and gain are 1 on the book's arm (the model audit says
    whether they are), so the control is the torque.

    Args:
        model: The compiled arm (two motors, one per hinge, as :func:`load` ensures).
        tau: Torques [N*m] in joint order (tau1, tau2), shape (..., 2).

    Returns:
        Controls [N*m] in actuator order, shape (..., nu), a new contiguous array.
    """
    return np.ascontiguousarray(np.asarray(tau)[..., model.actuator_trnid[:, 0]])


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
