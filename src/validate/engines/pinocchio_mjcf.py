"""An MJCF file in MuJoCo's terms, for judging Pinocchio's MJCF parser's reading of it.

The cross-check's third reading (:mod:`validate.crosscheck.reading`) and its top-level
bodies (:mod:`validate.crosscheck.toplevel`) ask MuJoCo what the file states and what its
compiler makes of the file as Pinocchio's parser reads it; this module is where they ask.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import mujoco

from validate.engines import inertial
from validate.engines.inertial import JointBody


def top_level(model: mujoco.MjModel) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """(body name, the names of the joints in its subtree) of each of the world's
    children, in MuJoCo's order (the file's)."""
    name = lambda obj, i: mujoco.mj_id2name(model, obj, i) or f"#{i}"  # noqa: E731
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    root_of = [int(model.body_rootid[int(model.jnt_bodyid[j])]) for j in range(model.njnt)]
    return tuple(
        (name(mujoco.mjtObj.mjOBJ_BODY, b),
         tuple(name(mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt) if root_of[j] == b))
        for b in roots
    )  # fmt: skip


def stated_masses(path: Path) -> dict[str, float]:
    """Body name -> the mass the MJCF file writes for it: an `<inertial>`'s mass (unless
    `inertiafromgeom="true"`), or the sum of its geoms' `mass` (a `<default>` class's
    included; the geoms in `inertiagrouprange`), raised to `boundmass` as MuJoCo's
    compiler is documented to. A body with a geom whose mass its volume and density give,
    and every body under `settotalmass` (the compiler rescales them), is left out."""
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError:
        return {}
    how, (low, high) = spec.compiler.inertiafromgeom, spec.compiler.inertiagrouprange
    if spec.compiler.settotalmass > 0:
        return {}
    geoms: dict[str, list[float]] = {}
    for geom in spec.geoms:
        if low <= geom.group <= high:
            geoms.setdefault(geom.parent.name, []).append(float(geom.mass))
    found = {}
    for body in spec.bodies[1:]:
        if body.explicitinertial and how != mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_TRUE:
            found[body.name] = float(body.mass)
        elif how != mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE:
            masses = geoms.get(body.name, [])
            if not any(math.isnan(m) for m in masses):
                found[body.name] = float(sum(masses))
    bound = float(spec.compiler.boundmass)
    return {name: max(m, bound) for name, m in found.items()}


def compiled_as(
    path: Path, *, visual: bool = False, defaulted: bool = False, unscaled: bool = False
) -> dict[str, JointBody] | None:
    """MuJoCo's bodies (:func:`inertial.mujoco_bodies`) of the MJCF file with Pinocchio's
    MJCF parser's known differences applied: `visual`, geoms with contype = conaffinity =
    0 carry no mass; `defaulted`, a geom mass its `<default>` class sets is left to the
    geom's volume at its density; `unscaled`, no `<compiler settotalmass>`. None when the
    file so changed does not compile."""
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        for geom in spec.geoms:
            if visual and geom.contype == 0 and geom.conaffinity == 0:
                geom.mass = 0.0
            default = spec.find_default(geom.classname.name) if defaulted else None
            if default is not None and float(geom.mass) == float(default.geom.mass):
                geom.mass = float("nan")  # MuJoCo then takes the volume at the density
        if unscaled:
            spec.compiler.settotalmass = -1.0
        with warnings.catch_warnings():  # settotalmass's deprecation
            warnings.simplefilter("ignore")
            return inertial.mujoco_bodies(spec.compile())
    except ValueError:
        return None
