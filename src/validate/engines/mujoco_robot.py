"""MuJoCo's model of a robot for `track`: the simulated file, with one motor per joint and
a site at the tracked frame.

`track` drives joint torques, so the model is compiled through `mujoco.MjSpec` with the
file's own actuators (if any) removed and one motor per joint added (gear 1, gain 1,
no bias, no control or force range: ctrl is the joint torque, to the bit). A site is
added to the body of the frame's parent joint at the frame's placement in that joint's
frame (from the URDF), so MuJoCo's own forward kinematics says where the frame is.
Neither addition has mass or changes a force; the removed actuators are named.

A robot's own URDF, simulated for a free-space move (`free_space=True`), has its contacts
and its dry friction switched off by MuJoCo's flags (`mjDSBL_CONTACT`,
`mjDSBL_FRICTIONLOSS`), each named when the model has it: a URDF's collision geometry is
drawn for planners (MuJoCo does not know which pairs a planner ignores, and the links of
most arms overlap at their joints in every pose), and dry friction is set-valued at rest
and a soft constraint in MuJoCo, which no torque computed from the plan can reproduce.
Joint damping, which is smooth and which Pinocchio reads from the URDF, stays: `track`
adds it to the torques.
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
        switched_off: The effects the model has that a free-space load switched off, each
            in words ("contacts of 12 collision geoms", ...); empty otherwise.
    """

    model: mujoco.MjModel
    joints: tuple[str, ...]
    removed: tuple[str, ...]
    warnings: tuple[str, ...]
    switched_off: tuple[str, ...] = ()


def load(
    path: Path,
    *,
    text: str | None,
    parent_joint: str,
    placement: tuple[FloatArray, FloatArray],
    free_space: bool = False,
) -> Simulated:
    """Compiles `path` (or `text` in its place, file paths absolute) for a torque-driven run.

    Args:
        path: The MJCF or URDF file.
        text: Its text with package paths resolved and undecodable meshes dropped, or None.
        parent_joint: The joint the tracked frame rides on (a joint of the file).
        placement: The frame in that joint's frame: position [m] (3,), rotation (3, 3).
        free_space: Switch contacts and dry friction off (see the module's docstring).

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
    off = _free_space(model) if free_space else ()
    return Simulated(model, joints, removed, tuple(texts), off)


def _free_space(model: mujoco.MjModel) -> tuple[str, ...]:
    """Switches `model`'s contacts and dry friction off; what it had, in words."""
    off = []
    colliding = int(np.count_nonzero((model.geom_contype | model.geom_conaffinity) != 0))
    if colliding > 1:
        off.append(f"contacts of its {colliding} collision geoms")
    friction = model.dof_frictionloss
    if np.any(friction > 0):
        off.append(
            f"dry friction of {int(np.count_nonzero(friction))} joints "
            f"(up to {float(friction.max()):.3g} N*m)"
        )
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(
        mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
    )
    return tuple(off)


def dissipated(
    model: mujoco.MjModel, qpos: FloatArray, qvel: FloatArray, ctrl: FloatArray, *, dt: float
) -> FloatArray:
    """The energy the joints' linear damping has taken out of a held-torque run [J],
    shape (N + 1,), from 0 at t = 0: the integral of q'^T D q' (D = `dof_damping`).

    Each step's integral is the trapezoid with its end correction (Euler-Maclaurin),
    h/2 (f0 + f1) - h^2/12 (f1' - f0'), f = q'^T D q', f' = 2 q'^T D q'', with q'' by
    `mj_forward` at both ends under that step's held torque: its error is O(h^5) a step,
    within RK4's own order, so the balance keeps the integrator's order.

    Args:
        qpos, qvel: The run's states, shape (N + 1, nv). ctrl: The held torques, (N, nv).
        dt: The run's step [s].
    """
    damping = np.asarray(model.dof_damping, dtype=float)
    out = np.zeros(len(qpos))
    if not np.any(damping) or len(ctrl) == 0:
        return out
    if qpos.shape != (len(ctrl) + 1, model.nv) or qvel.shape != qpos.shape:
        raise ValueError(f"qpos and qvel must have shape ({len(ctrl) + 1}, {model.nv})")
    h = dt
    data = mujoco.MjData(model)
    acc = np.empty((2, len(ctrl), model.nv))
    for k, c in enumerate(ctrl):
        if not (np.all(np.isfinite(qpos[k : k + 2])) and np.all(np.isfinite(qvel[k : k + 2]))):
            acc[:, k:] = np.nan  # a diverged run's NaN rows are not states
            break
        data.ctrl[:] = c
        for end in (0, 1):
            data.qpos[:], data.qvel[:] = qpos[k + end], qvel[k + end]
            mujoco.mj_forward(model, data)
            acc[end, k] = data.qacc
    f = (qvel * qvel) @ damping
    slope = 2.0 * ((qvel[:-1] * acc[0]) @ damping), 2.0 * ((qvel[1:] * acc[1]) @ damping)
    per_step = 0.5 * h * (f[:-1] + f[1:]) - h * h / 12.0 * (slope[1] - slope[0])
    out[1:] = np.cumsum(per_step)
    return out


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


def damping_rate(model: mujoco.MjModel, qpos: FloatArray) -> FloatArray:
    """The fastest decay rate of the joints' linear damping alone [1/s] at each row of
    `qpos` (n, nq): the largest eigenvalue of M(q)^-1 D (D = `dof_damping`, M MuJoCo's
    mass matrix, armature included), real and >= 0 as M is symmetric positive definite.
    An explicit integrator's step must stay within its stability limit over this rate."""
    damping = np.asarray(model.dof_damping, dtype=float)
    rate = np.zeros(len(qpos))
    if not np.any(damping):
        return rate
    data = mujoco.MjData(model)
    mass = np.empty((model.nv, model.nv))
    root = np.sqrt(damping)
    for k, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, mass)
        # M^-1 D is similar to D^1/2 M^-1 D^1/2, symmetric: its eigenvalues by eigvalsh.
        rate[k] = float(np.linalg.eigvalsh(root[:, None] * np.linalg.inv(mass) * root).max())
    return rate
