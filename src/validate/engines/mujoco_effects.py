"""What the model's settings do to the arm over the task's states: the audit by effect.

A file can state a setting that does nothing on a task (a damping its `<flag>` switches
off, a `ctrlrange` far wider than any torque of the task, a joint limit the arm never
reaches, gravity along the hinge axes) and a setting can act that no attribute of the
book's list names (an actuator's `actuatorfrcrange`, a disabled actuator group). So the
audit asks MuJoCo what each setting does, at the task's own states:

* :func:`setting_effects`: for each setting the model has, `mj_inverse` as loaded minus
  `mj_inverse` on a copy with that one setting made the book's (damping zeroed, limits switched
  off, ...): the joint force the setting adds where the arm goes;
* :func:`actuator_map`: the joint force the motors apply for the controls of the task's
  torques (`qfrc_actuator` after `mj_forward`), minus those torques: whatever gear, gain,
  bias, ranges, clamping, dynamics, delay or disabled groups do to the command;
* :func:`forward`: `mj_forward`'s `qacc` for the task's states and controls, which the
  audit holds to the book's forward dynamics.

Each returns per-state arrays in joint order; judging them is the checks' job.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines.mujoco_arm import controls
from validate.engines.mujoco_model import DAMPING_ARRAYS, inverse, warning_texts

_D = mujoco.mjtDisableBit


def _any(model: mujoco.MjModel, *names: str) -> bool:
    """Whether any of the named arrays (those this MuJoCo has) holds a nonzero entry."""
    return any(np.any(getattr(model, n)) for n in names if hasattr(model, n))


def _zeroed(*names: str) -> Callable[[mujoco.MjModel], None]:
    def edit(model: mujoco.MjModel) -> None:
        for name in names:
            if hasattr(model, name):  # some fields are MuJoCo 4's only
                getattr(model, name)[:] = 0.0

    return edit


def _disabled(flag: int) -> Callable[[mujoco.MjModel], None]:
    def edit(model: mujoco.MjModel) -> None:
        model.opt.disableflags |= int(flag)

    return edit


def _gravity_in_book_direction(model: mujoco.MjModel) -> None:
    """Gravity made the book's: its -y component kept, its x and z components removed."""
    model.opt.gravity[0] = 0.0
    model.opt.gravity[2] = 0.0


def _still_fluid(model: mujoco.MjModel) -> None:
    model.opt.density = 0.0
    model.opt.viscosity = 0.0
    model.opt.wind[:] = 0.0


def _on(model: mujoco.MjModel, flag: int) -> bool:
    return not model.opt.disableflags & int(flag)


@dataclass(frozen=True)
class Setting:
    """One setting the book's arm does not have.

    Attributes:
        present: Whether the compiled model has it at all; a setting it lacks adds
            exactly nothing (no coefficient, no row, no force), so no pass is made.
        edit: Makes it the book's on a copy of the model (a coefficient zeroed rather
            than switched off by flag where the flag would take other forces along:
            MuJoCo's DAMPER and SPRING flags both set drop every passive force).
    """

    present: Callable[[mujoco.MjModel], bool]
    edit: Callable[[mujoco.MjModel], None]


_SPRINGS = ("jnt_stiffness", "jnt_stiffnesspoly", "tendon_stiffness", "tendon_stiffnesspoly")
_ARMATURE = ("dof_armature", "actuator_armature")
SETTINGS: dict[str, Setting] = {
    "damping": Setting(lambda m: _any(m, *DAMPING_ARRAYS), _zeroed(*DAMPING_ARRAYS)),
    "springs": Setting(lambda m: _any(m, *_SPRINGS), _zeroed(*_SPRINGS)),
    "armature": Setting(lambda m: _any(m, *_ARMATURE), _zeroed(*_ARMATURE)),
    "frictionloss": Setting(
        lambda m: _any(m, "dof_frictionloss", "tendon_frictionloss"),
        _disabled(_D.mjDSBL_FRICTIONLOSS),
    ),
    "limits": Setting(
        lambda m: _any(m, "jnt_limited", "tendon_limited"), _disabled(_D.mjDSBL_LIMIT)
    ),
    "contacts": Setting(
        lambda m: _on(m, _D.mjDSBL_CONTACT) and (m.npair > 0 or m.ngeom > 0),
        _disabled(_D.mjDSBL_CONTACT),
    ),
    "equality": Setting(lambda m: m.neq > 0, _disabled(_D.mjDSBL_EQUALITY)),
    "fluid": Setting(lambda m: bool(m.opt.density or m.opt.viscosity), _still_fluid),
    "gravcomp": Setting(lambda m: _any(m, "body_gravcomp"), _zeroed("body_gravcomp")),
    "gravity direction": Setting(
        lambda m: bool(m.opt.gravity[0] or m.opt.gravity[2]), _gravity_in_book_direction
    ),
}


def setting_effects(
    model: mujoco.MjModel, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> dict[str, FloatArray]:
    """The joint force [N*m] each setting of SETTINGS adds at the states (q, qd, qdd).

    Args:
        model: The compiled arm; not changed.
        q, qd, qdd: Joint angles, rates, accelerations of the task, shape (n, 2).

    Returns:
        Setting -> mj_inverse(model) - mj_inverse(model with the setting made the
        book's), shape (n, 2): zero (to round-off) for a setting that does nothing there,
        exactly zero for one the model does not have.
    """
    found: dict[str, FloatArray] = {}
    loaded: FloatArray | None = None
    for name, setting in SETTINGS.items():
        if not setting.present(model):
            found[name] = np.zeros_like(q, dtype=float)
            continue
        if loaded is None:
            loaded = inverse(model, q, qd, qdd).tau
        book = copy.copy(model)
        setting.edit(book)
        found[name] = loaded - inverse(book, q, qd, qdd).tau
    return found


@dataclass(frozen=True)
class Forward:
    """`mj_forward` at the task's states with the controls of the task's torques.

    Attributes:
        qacc: MuJoCo's joint accelerations [rad/s^2], shape (n, 2).
        actuator_gap: What the motors apply beyond the commanded torques,
            qfrc_actuator - tau [N*m], shape (n, 2): zero for plain torque motors,
            whatever gear, gain, bias, ranges, clamping, dynamics, delay or disabled
            actuator groups do otherwise.
    """

    qacc: FloatArray
    actuator_gap: FloatArray


def forward(model: mujoco.MjModel, q: FloatArray, qd: FloatArray, tau: FloatArray) -> Forward:
    """`mj_forward` at each state (q, qd) [rad], [rad/s] with the controls of `tau` [N*m]
    (joint order, :func:`validate.engines.mujoco_arm.controls`), all shape (n, 2).

    Each state starts from the model's initial MjData (activations, control history and
    everything else as a run starts), so an actuator state the torques do not set shows.
    """
    ctrl = controls(model, tau)
    data = mujoco.MjData(model)
    # A state as a run starts it: activations, the control history and plugin state as
    # MjData makes them, and no warm start of the constraint solver. Without the first
    # three only the warm start carries from one state to the next, and it is zeroed.
    fresh = mujoco.MjData(model) if model.na or _history(model) or model.nplugin else None
    qacc, frc = np.empty((len(q), model.nv)), np.empty((len(q), model.nv))
    # Each attribute access of an MjData builds a new array: take the views once.
    qpos, qvel, u, warm = data.qpos, data.qvel, data.ctrl, data.qacc_warmstart
    with warning_texts():
        for k in range(len(q)):
            if fresh is not None:
                mujoco.mj_copyData(data, model, fresh)
            qpos[:], qvel[:], u[:], warm[:] = q[k], qd[k], ctrl[k], 0.0
            mujoco.mj_forward(model, data)
            qacc[k] = data.qacc
            frc[k] = data.qfrc_actuator
    return Forward(qacc=qacc, actuator_gap=frc - tau)


def _history(model: mujoco.MjModel) -> bool:
    """Whether any actuator keeps a control history (a delay)."""
    return bool(np.any(getattr(model, "actuator_history", np.zeros(1))))
