"""MuJoCo adapter for any model with hinge or slide joints (MJCF or URDF).

The base of the MuJoCo side: compile a file, list its joints, and evaluate over many
states `mj_inverse` (with chosen effects switched off), M, c, G and the passive forces,
the forward -> inverse round trip and MuJoCo's energy. Every `mj_inverse` call of the
harness is in this module but the attribution's shared passes
(:mod:`validate.engines.mujoco_passes`, bit for bit :func:`inverse`). The book's arm
(:mod:`validate.engines.mujoco_arm`) and the open-loop runs
(:mod:`validate.engines.mujoco_sim`) build on it. Only the modules of
:mod:`validate.engines` import an engine; what they return is numpy arrays and frozen
dataclasses of plain numbers.
"""

from __future__ import annotations

import contextlib
import copy
import re
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from validate.arm.closed_form import DynamicsTerms
from validate.arrays import FloatArray
from validate.errors import ValidateError

# The compiled model's type, for annotations outside the engines.
Model = mujoco.MjModel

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
# Effects switched off by editing a copy of the model rather than by a flag: rotor
# inertia, gravity compensation (body_gravcomp), fluid forces (density, viscosity, wind)
# and the springs and dampers of tendons alone (SPRING and DAMPER take joints' too).
EDITS = ("armature", "gravcomp", "fluid", "tendons")
EFFECTS = (*DISABLE_FLAGS, *EDITS)
DAMPING_ARRAYS = (  # every damping coefficient of MuJoCo 4.2 (mjDSBL_DAMPER's): the one list
    "dof_damping", "dof_dampingpoly", "tendon_damping", "tendon_dampingpoly",
    "actuator_damping", "actuator_dampingpoly", "flex_damping", "flex_edgedamping",
)  # fmt: skip
_KINDS = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
_NOT_HINGE = "replace it by slides and hinges (as dm_control's hopper: rootx, rootz, rooty)"
# package://NAME/... (and the package:///NAME/... some URDFs write).
_PACKAGE = re.compile(r"package:///?([^/\"']+)/")


@dataclass(frozen=True)
class Joint:
    """One 1-dof joint as MuJoCo compiled it.

    Attributes:
        name: The joint's name (matched against Pinocchio's by name).
        kind: "hinge", "slide" or "free".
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
    path: Path, *, package_dirs: Iterable[Path] = (), text: str | None = None
) -> tuple[mujoco.MjModel, tuple[str, ...]]:
    """Compiles an MJCF or URDF file.

    A URDF's `package://NAME/...` mesh paths are resolved against the folders in
    `package_dirs` that hold a NAME folder (MuJoCo knows no ROS packages). With `text`,
    that text is compiled in place of the file's (its file paths must be absolute).

    Returns:
        (model, warnings): the compiled model; the texts of MuJoCo's compile warnings.

    Raises:
        ValidateError: unreadable file or compile error.
    """
    with warning_texts() as texts:
        try:
            given = text is not None
            text = path.read_text("utf-8") if text is None else text
            if _PACKAGE.search(text) or given:
                model = mujoco.MjModel.from_xml_string(resolve_packages(text, package_dirs))
            else:
                model = mujoco.MjModel.from_xml_path(str(path))
        except (ValueError, OSError, UnicodeDecodeError) as exc:
            why = " ".join(line.strip() for line in str(exc).splitlines() if line.strip())
            raise ValidateError(f"model file {path} does not compile in MuJoCo: {why}") from None
    return model, tuple(texts)


def resolve_packages(text: str, package_dirs: Iterable[Path]) -> str:
    dirs = list(package_dirs)

    def absolute(match: re.Match[str]) -> str:
        for folder in dirs:
            if (folder / match[1]).is_dir():
                return f"{(folder / match[1]).resolve()}/"
        raise ValidateError(f"mesh path package://{match[1]}/ names a package found in none of "
                            f"{[str(d) for d in dirs]}; pass --package-dir DIR, DIR the folder "
                            f"holding {match[1]}/ (or give plain file paths)")  # fmt: skip

    return _PACKAGE.sub(absolute, text)


def joints(model: mujoco.MjModel, *, free: bool = False) -> tuple[Joint, ...]:
    """The model's joints in MuJoCo's dof order; with `free` (the cross-check's), free
    joints too (kind "free", 7 qpos and 6 dofs: :mod:`.free_joint` maps them to
    Pinocchio's free flyer) and unnamed joints, named "#j" as everywhere in the harness.

    Raises:
        ValidateError: a joint not a named hinge or slide (or free, with `free`): ball
            joints, and free or unnamed ones without `free` (the track's fixed-base arms).
    """
    kinds = {**_KINDS, int(mujoco.mjtJoint.mjJNT_FREE): "free"} if free else _KINDS
    found = []
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or (f"#{j}" if free else "")
        kind = kinds.get(int(model.jnt_type[j]))
        if kind is None or not name:
            what = mujoco.mjtJoint(model.jnt_type[j]).name.removeprefix("mjJNT_").lower()
            taken = "named hinges, slides and free joints" if free else "named hinges and slides"
            raise ValidateError(f"joint {name or j!r} is {'a' if name else 'an unnamed'} {what} "
                                f"joint; the cross-check takes {taken} only: "
                                f"{'name it' if kind else _NOT_HINGE}")  # fmt: skip
        dof = int(model.jnt_dofadr[j])
        found.append(Joint(name=name, kind=kind, limited=bool(model.jnt_limited[j]),
                           range=(float(model.jnt_range[j, 0]), float(model.jnt_range[j, 1])),
                           damping=float(model.dof_damping[dof]),
                           armature=float(model.dof_armature[dof]),
                           stiffness=float(model.jnt_stiffness[j]),
                           frictionloss=float(model.dof_frictionloss[dof])))  # fmt: skip
    return tuple(found)


def gravity(model: mujoco.MjModel) -> tuple[float, float, float]:
    """The gravity MuJoCo applies [m/s^2]: opt.gravity, or zero under <flag gravity="disable"/>."""
    g = model.opt.gravity * (not model.opt.disableflags & DISABLE_FLAGS["gravity"]) + 0.0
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

    `mj_inverse` reads whatever `qacc` holds, so it is set for every state. The result
    is `qfrc_inverse`: the generalized force the actuators must supply, i.e. the joint
    torque for a gear-1 motor.

    Args:
        model: The compiled model; not changed.
        q, qd, qdd: Joint positions (n, nq), velocities and accelerations (n, nv).
        off: Names from EFFECTS.
    """
    n = _same_shape(model, q=q, qd=qd, qdd=qdd)
    switched = switched_off(model, off)
    data = mujoco.MjData(switched)
    tau = np.empty((n, model.nv))
    contact_states = constraint_states = 0
    # Each attribute access of an MjData builds a new array: take the views once.
    qpos, qvel, qacc, qfrc = data.qpos, data.qvel, data.qacc, data.qfrc_inverse
    with warning_texts() as texts:
        for k in range(n):
            qpos[:] = q[k]
            qvel[:] = qd[k]
            qacc[:] = qdd[k]
            mujoco.mj_inverse(switched, data)
            tau[k] = qfrc
            contact_states += data.ncon > 0
            # Equality, friction-loss and limit rows: every row but the contacts'.
            constraint_states += data.ne + data.nf + data.nl > 0
    return Inverse(
        tau=tau,
        contact_states=int(contact_states),
        constraint_states=int(constraint_states),
        warnings=warnings(data, texts),
    )


def switched_off(model: mujoco.MjModel, off: Iterable[str]) -> mujoco.MjModel:
    """A copy of `model` with the named effects (from EFFECTS) switched off; `model` if none.

    The copy has the sizes of `model`, so an MjData made for one serves the other.
    """
    off = tuple(off)
    switched = copy.copy(model) if off else model
    for effect in off:
        _switch_off(switched, effect)
    if {"damping", "springs"} <= set(off) and not {"gravcomp", "fluid"} <= set(off):
        # With DAMPER and SPRING both set MuJoCo drops every passive force, gravity
        # compensation and fluid included: take damping out by its coefficients instead.
        switched.opt.disableflags &= ~int(DISABLE_FLAGS["damping"])
        for name in DAMPING_ARRAYS:
            getattr(switched, name)[:] = 0.0
    return switched


def _switch_off(model: mujoco.MjModel, effect: str) -> None:
    """Switches one effect of EFFECTS off in `model` (a copy the caller owns)."""
    if effect == "armature":
        model.dof_armature[:] = 0.0
    elif effect == "gravcomp":
        model.body_gravcomp[:] = 0.0
    elif effect == "fluid":
        model.opt.density = 0.0
        model.opt.viscosity = 0.0
        model.opt.wind[:] = 0.0
    elif effect == "tendons":
        model.tendon_stiffness[:] = 0.0
        model.tendon_damping[:] = 0.0
    else:
        model.opt.disableflags |= DISABLE_FLAGS[effect]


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


def _same_shape(model: mujoco.MjModel, **arrays: FloatArray) -> int:
    """The common length n of states: `q` of shape (n, nq), every other array (n, nv)."""
    shapes = {name: np.shape(a) for name, a in arrays.items()}
    want = {name: (model.nq if name in ("q", "qpos") else model.nv) for name in arrays}
    n = next(iter(shapes.values()))[0] if len(next(iter(shapes.values()))) == 2 else -1
    if any(s != (n, want[name]) for name, s in shapes.items()):
        raise ValueError(f"expected shapes (n, nq={model.nq}) for q, else (n, {model.nv}), "
                         f"got {shapes}")  # fmt: skip
    return n


@dataclass(frozen=True)
class RoundTrip:
    """MuJoCo's forward then inverse dynamics of given torques; arrays of shape (n, 2).

    Attributes:
        qacc: `mj_forward`'s joint acceleration for ctrl = tau [rad/s^2].
        qfrc_actuator: The joint force the actuators made of ctrl [N*m].
        qfrc_inverse: `mj_inverse` of that qacc: the joint force it takes [N*m].
    """

    qacc: FloatArray
    qfrc_actuator: FloatArray
    qfrc_inverse: FloatArray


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
    _same_shape(model, qpos=qpos, qvel=qvel)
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
    n = _same_shape(model, q=q, qd=qd)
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
    n = _same_shape(model, q=q, qd=qd, tau=tau)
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
