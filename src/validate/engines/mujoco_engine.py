"""MuJoCo adapter: load and describe the MJCF arm; inverse dynamics and its terms.

Open-loop runs are in :mod:`validate.engines.mujoco_sim`. Only the modules of
:mod:`validate.engines` import an engine; everything they return is numpy arrays or
frozen dataclasses of plain numbers.
"""

from __future__ import annotations

import contextlib
import copy
from collections.abc import Iterator, Sequence
from pathlib import Path

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.errors import ValidateError
from validate.facts import ModelFacts
from validate.scenario import Arm
from validate.terms import DynamicsTerms, RoundTrip

SITE_NAME = "end_effector"

# The compiled model's type, for annotations outside the engines.
Model = mujoco.MjModel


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


def subtree(model: mujoco.MjModel, root: int) -> set[int]:
    bodies = {root}
    for b in range(root + 1, model.nbody):
        if model.body_parentid[b] in bodies:
            bodies.add(b)
    return bodies


def facts(model: mujoco.MjModel) -> ModelFacts:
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
    return ModelFacts(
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
        timestep=float(model.opt.timestep),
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


def inverse_dynamics(
    model: mujoco.MjModel, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> tuple[FloatArray, tuple[str, ...]]:
    """Joint forces for given motions by `mj_inverse`.

    `mj_inverse` reads whatever `qacc` holds, so it is set for every state. The result
    is `qfrc_inverse`: the generalized force the actuators must supply, i.e. the joint
    torque for a gear-1 motor.

    Args:
        model: The compiled arm.
        q, qd, qdd: Joint positions [rad], velocities [rad/s] and accelerations
            [rad/s^2], each shape (n, 2).

    Returns:
        (tau, warnings): tau in [N*m], shape (n, 2); the names of MuJoCo warnings raised.
    """
    n = _same_shape(q=q, qd=qd, qdd=qdd)
    data = mujoco.MjData(model)
    tau = np.empty((n, model.nv))
    with warning_texts() as texts:
        for k in range(n):
            data.qpos[:] = q[k]
            data.qvel[:] = qd[k]
            data.qacc[:] = qdd[k]
            mujoco.mj_inverse(model, data)
            tau[k] = data.qfrc_inverse
    return tau, warnings(data, texts)


@contextlib.contextmanager
def warning_texts() -> Iterator[list[str]]:
    """Collects the text of MuJoCo's warnings while the block runs.

    MuJoCo's default handler prints each warning and appends it to MUJOCO_LOG.TXT in the
    working directory; the harness reports warnings as a failing check instead.
    """
    texts: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(texts.append)
    try:
        yield texts
    finally:
        mujoco.set_mju_user_warning(previous)


def warnings(data: mujoco.MjData, texts: Sequence[str] = ()) -> tuple[str, ...]:
    """MuJoCo warnings counted in `data`, as 'mjWARN_NAME (count)', then each distinct text."""
    found = []
    for w in mujoco.mjtWarning.__members__.values():
        if int(w) >= len(data.warning):
            continue
        count = int(data.warning[int(w)].number)
        if count:
            found.append(f"{w.name} ({count}x)")
    return tuple(found) + tuple(dict.fromkeys(t.strip() for t in texts))


def _same_shape(**arrays: FloatArray) -> int:
    shapes = {name: np.shape(a) for name, a in arrays.items()}
    first = next(iter(shapes.values()))
    if len(first) != 2 or first[1] != 2 or any(s != first for s in shapes.values()):
        raise ValueError(f"expected equal shapes (n, 2), got {shapes}")
    return first[0]


def energies(model: mujoco.MjModel, qpos: FloatArray, qvel: FloatArray) -> FloatArray:
    """MuJoCo's own potential and kinetic energy of each state (flag `mjENBL_ENERGY`).

    Computed by `mj_forward` on each recorded state: after an RK4 step `data.energy`
    belongs to the last stage, not to the new state.

    Args:
        model: The compiled arm (a copy gets the energy flag).
        qpos, qvel: States [rad], [rad/s], shape (n, 2).

    Returns:
        (potential, kinetic) per state in [J], shape (n, 2).
    """
    _same_shape(qpos=qpos, qvel=qvel)
    energy_model = copy.copy(model)
    energy_model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(energy_model)
    out = np.empty((len(qpos), 2))
    for k in range(len(qpos)):
        data.qpos[:] = qpos[k]
        data.qvel[:] = qvel[k]
        mujoco.mj_forward(energy_model, data)
        out[k] = data.energy
    return out


def dynamics_terms(
    model: mujoco.MjModel, q: FloatArray, qd: FloatArray
) -> tuple[DynamicsTerms, FloatArray]:
    """MuJoCo's mass matrix, velocity terms, gravity and passive forces, state by state.

    tau = M(q) qdd + c(q, qd) + G(q) (+ the passive forces MuJoCo adds on its own side):
    M is `mj_fullM` of `qM`; G is `qfrc_bias` at zero velocity; c is `qfrc_bias` at qd
    with gravity switched off (`mjDSBL_GRAVITY`); passive is `qfrc_passive` at (q, qd).

    Args:
        model: The compiled arm.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, 2).

    Returns:
        (terms, passive): M [kg*m^2] (n, 2, 2), c and G [N*m] (n, 2); passive [N*m] (n, 2).
    """
    n = _same_shape(q=q, qd=qd)
    no_gravity = copy.copy(model)
    no_gravity.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_GRAVITY
    data, data0 = mujoco.MjData(model), mujoco.MjData(no_gravity)
    mass = np.empty((n, model.nv, model.nv))
    velocity, gravity, passive = (np.empty((n, model.nv)) for _ in range(3))
    for k in range(n):
        data.qpos[:] = q[k]
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        gravity[k] = data.qfrc_bias
        mujoco.mj_fullM(model, data, mass[k])
        data.qvel[:] = qd[k]
        mujoco.mj_forward(model, data)
        passive[k] = data.qfrc_passive
        data0.qpos[:] = q[k]
        data0.qvel[:] = qd[k]
        mujoco.mj_forward(no_gravity, data0)
        velocity[k] = data0.qfrc_bias
    return DynamicsTerms(mass=mass, velocity=velocity, gravity=gravity), passive


def round_trip(model: mujoco.MjModel, q: FloatArray, qd: FloatArray, tau: FloatArray) -> RoundTrip:
    """`mj_forward` with ctrl = tau, then `mj_inverse` of the resulting `qacc`.

    Args:
        model: The compiled arm.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, 2).
        tau: Motor controls [N*m], shape (n, 2).
    """
    n = _same_shape(q=q, qd=qd, tau=tau)
    data = mujoco.MjData(model)
    qacc, actuator, inverse = (np.empty((n, model.nv)) for _ in range(3))
    for k in range(n):
        data.qpos[:] = q[k]
        data.qvel[:] = qd[k]
        data.ctrl[:] = tau[k]
        mujoco.mj_forward(model, data)
        qacc[k] = data.qacc
        actuator[k] = data.qfrc_actuator
        # mj_inverse reads qacc, which mj_forward has just left in data.
        mujoco.mj_inverse(model, data)
        inverse[k] = data.qfrc_inverse
    return RoundTrip(qacc=qacc, qfrc_actuator=actuator, qfrc_inverse=inverse)
