"""What each library read from the file, body by body, for the cross-check to compare.

Per moving body (one per 1-dof joint, with every body welded to it merged in), the
inertial parameters and the joint's placement at q = 0, all in the world frame: the
common frame of both libraries at the configuration the cross-check's q = 0 means.
MuJoCo keeps welded bodies apart (or fuses them, `fusestatic`); Pinocchio merges a
fixed joint's link into its parent joint's inertia; summing the welded bodies with the
parallel-axis theorem puts both at the level of the joints. Also the passive forces a
MuJoCo model has beyond its joints' springs and dampers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from validate.arrays import FloatArray
from validate.engines.mujoco_model import DAMPING_ARRAYS


@dataclass(frozen=True)
class JointBody:
    """The body a joint moves, as one library read it; world frame at q = 0.

    Attributes:
        joint: The joint's name.
        parent: The name of the joint it rides on ("" for the base).
        bodies: The names of the bodies merged in (the joint's own first).
        mass: Total mass [kg].
        com: Centre of mass [m], shape (3,).
        inertia: Rotational inertia about the centre of mass, world axes [kg*m^2], (3, 3).
        anchor: A point on the joint axis (the joint frame's origin) [m], shape (3,).
        axis: Unit vector of the hinge axis or slide direction, shape (3,).
        visual_geoms: Geoms of these bodies with contype = conaffinity = 0 (MuJoCo only:
            Pinocchio's MJCF parser ignores their mass).
    """

    joint: str
    parent: str
    bodies: tuple[str, ...]
    mass: float
    com: FloatArray
    inertia: FloatArray
    anchor: FloatArray
    axis: FloatArray
    visual_geoms: int = 0


def _merge(
    parts: list[tuple[float, FloatArray, FloatArray]],
) -> tuple[float, FloatArray, FloatArray]:
    """Mass, COM and inertia about the COM of rigidly joined parts (m, com, I_com)."""
    mass = float(sum(m for m, _, _ in parts))
    if mass == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        r = c - com
        inertia += i + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return mass, np.asarray(com, dtype=float), inertia


def mujoco_bodies(model: mujoco.MjModel) -> dict[str, JointBody]:
    """Joint name -> the body it moves, as MuJoCo compiled it, at qpos = 0."""
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(model, data)
    name = lambda obj, i: mujoco.mj_id2name(model, obj, i) or f"#{i}"  # noqa: E731
    # The joint that moves each body: its own last joint, else its parent's.
    owner = [-1] * model.nbody
    for b in range(1, model.nbody):
        n = int(model.body_jntnum[b])
        owner[b] = int(model.body_jntadr[b]) + n - 1 if n else owner[int(model.body_parentid[b])]
    visual = np.zeros(model.nbody, dtype=int)
    for g in range(model.ngeom):
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            visual[model.geom_bodyid[g]] += 1
    found = {}
    for j in range(model.njnt):
        members = [b for b in range(model.nbody) if owner[b] == j]
        parts = []
        for b in members:
            R = data.ximat[b].reshape(3, 3)
            parts.append((float(model.body_mass[b]), data.xipos[b].copy(),
                          R @ np.diag(model.body_inertia[b]) @ R.T))  # fmt: skip
        mass, com, inertia = _merge(parts)
        parent_body = int(model.body_parentid[int(model.jnt_bodyid[j])])
        parent = owner[parent_body] if parent_body else -1
        # A second joint of the same body rides on the first.
        if int(model.jnt_bodyid[j]) == int(model.jnt_bodyid[j - 1]) and j > 0:
            parent = j - 1
        found[name(mujoco.mjtObj.mjOBJ_JOINT, j)] = JointBody(
            joint=name(mujoco.mjtObj.mjOBJ_JOINT, j),
            parent=name(mujoco.mjtObj.mjOBJ_JOINT, parent) if parent >= 0 else "",
            bodies=tuple(name(mujoco.mjtObj.mjOBJ_BODY, b) for b in members),
            mass=mass, com=com, inertia=inertia,
            anchor=data.xanchor[j].copy(),
            axis=data.xaxis[j] / np.linalg.norm(data.xaxis[j]),
            visual_geoms=int(visual[members].sum()) if members else 0,
        )  # fmt: skip
    return found


def pinocchio_bodies(model: pin.Model) -> dict[str, JointBody]:
    """Joint name -> the body it moves, as Pinocchio read it, at every angle 0.

    Pinocchio keeps one inertia per joint (fixed links already merged into it, in the
    joint's frame): moved to the world frame by the joint's placement oMi.
    """
    data = model.createData()
    q = pin.neutral(model)  # cos 0, sin 0 = (1, 0) for a continuous joint: angle 0
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    bodies: dict[int, list[str]] = {}
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY:
            bodies.setdefault(int(frame.parentJoint), []).append(frame.name)
    found = {}
    for i in range(1, model.njoints):
        Y, oMi = model.inertias[i], data.oMi[i]
        R = np.asarray(oMi.rotation)
        J = pin.getJointJacobian(model, data, i, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        column = np.asarray(J).reshape(6, model.nv)[:, model.joints[i].idx_v]
        # A hinge turns about its axis (angular part); a slide moves along it (linear).
        axis = column[3:] if np.linalg.norm(column[3:]) > 0 else column[:3]
        parent = int(model.parents[i])
        found[model.names[i]] = JointBody(
            joint=model.names[i],
            parent=model.names[parent] if parent else "",
            bodies=tuple(bodies.get(i, ())),
            mass=float(Y.mass),
            com=np.asarray(oMi.act(np.asarray(Y.lever)), dtype=float),
            inertia=R @ np.asarray(Y.inertia) @ R.T,
            anchor=np.asarray(oMi.translation, dtype=float).copy(),
            axis=axis / np.linalg.norm(axis),
        )
    return found


@dataclass(frozen=True)
class ParserGaps:
    """What an MJCF file sets that Pinocchio's MJCF parser does not read.

    Attributes:
        settotalmass: `<compiler settotalmass>` [kg] (MuJoCo scales every body's mass and
            inertia to that total), None when unset.
        default_mass_geoms: Body name -> its geoms whose `mass` comes from a `<default>`
            class (Pinocchio gives them density 1000 instead); bodies without none.
    """

    settotalmass: float | None = None
    default_mass_geoms: dict[str, int] = field(default_factory=dict)


def parser_gaps(path: Path) -> ParserGaps:
    """The MJCF file's settings Pinocchio's MJCF parser ignores (none if MuJoCo cannot
    read the file). A geom counts when its class sets a mass and the geom has that mass
    (an explicit mass equal to its class's is counted too: only a likely cause)."""
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError:
        return ParserGaps()
    total = float(spec.compiler.settotalmass)
    found: dict[str, int] = {}
    for geom in spec.geoms:
        body = geom.parent.name
        if not body or body == "world" or (geom.contype == 0 and geom.conaffinity == 0):
            continue  # the world's geoms move nothing; visual geoms have their own cause
        default = spec.find_default(geom.classname.name)
        mass = float(default.geom.mass) if default is not None else float("nan")
        if not np.isnan(mass) and float(geom.mass) == mass:
            found[body] = found.get(body, 0) + 1
    return ParserGaps(settotalmass=total if total > 0 else None, default_mass_geoms=found)


def top_level_bodies(model: mujoco.MjModel) -> tuple[str, ...]:
    """The names of the bodies that are the world's children, in MuJoCo's order."""
    return tuple(
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"#{b}"
        for b in range(1, model.nbody)
        if model.body_parentid[b] == 0
    )


@dataclass(frozen=True)
class PassiveFacts:
    """The passive forces a model has beyond its joints' own springs and dampers.

    Attributes:
        tendons: (name, stiffness [N/m], damping [N*s/m]) of each tendon with either.
        gravcomp: (body name, fraction of its weight compensated) of each such body.
        density: Fluid density [kg/m^3].
        viscosity: Fluid viscosity [Pa*s].
        wind: Fluid velocity [m/s], shape (3,).
    """

    tendons: tuple[tuple[str, float, float], ...]
    gravcomp: tuple[tuple[str, float], ...]
    density: float
    viscosity: float
    wind: tuple[float, float, float]

    @property
    def fluid(self) -> bool:
        return self.density != 0.0 or self.viscosity != 0.0


def passive_facts(model: mujoco.MjModel) -> PassiveFacts:
    """Tendon springs and dampers, gravity compensation and the fluid, as compiled."""
    tendons = tuple(
        (
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_TENDON, t) or f"tendon {t}",
            float(model.tendon_stiffness[t]),
            float(model.tendon_damping[t]),
        )
        for t in range(model.ntendon)
        if model.tendon_stiffness[t] != 0.0 or model.tendon_damping[t] != 0.0
    )
    gravcomp = tuple(
        (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body {b}",
         float(model.body_gravcomp[b]))
        for b in range(model.nbody)
        if model.body_gravcomp[b] != 0.0
    )  # fmt: skip
    w = model.opt.wind
    return PassiveFacts(
        tendons=tendons,
        gravcomp=gravcomp,
        density=float(model.opt.density),
        viscosity=float(model.opt.viscosity),
        wind=(float(w[0]), float(w[1]), float(w[2])),
    )


# Model arrays whose being all zero means an effect is absent: removing it cannot
# change mj_inverse's result, so its pass need not be made.
_ABSENT_IF_ZERO = {
    "gravcomp": ("body_gravcomp",),
    "fluid": (),  # density and viscosity, below
    "damping": DAMPING_ARRAYS,
    "springs": ("jnt_stiffness", "jnt_stiffnesspoly", "tendon_stiffness",
                "tendon_stiffnesspoly", "flex_stiffness", "flex_edgestiffness"),
    "armature": ("dof_armature",),
}  # fmt: skip


def absent_effects(
    model: mujoco.MjModel, *, contact_states: int, constraint_states: int
) -> set[str]:
    """The effects a MuJoCo model does not have, given its as-loaded pass's row counts.

    Contacts and constraints are absent when no state had such rows; the passive forces
    and armature when every coefficient is zero; fluid when density and viscosity are.
    """
    absent = set()
    if contact_states == 0:
        absent.add("contacts")
    if constraint_states == 0:
        absent.add("constraints")
    for effect, arrays in _ABSENT_IF_ZERO.items():
        if all(not np.any(getattr(model, name, np.zeros(0))) for name in arrays):
            absent.add(effect)
    if model.opt.density != 0.0 or model.opt.viscosity != 0.0:
        absent.discard("fluid")
    return absent
