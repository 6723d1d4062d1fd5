"""Pinocchio's own reading of a run's MJCF file: a finding beside the run, never a check.

The run's RNEA is Pinocchio's algorithm on MuJoCo's compiled parameters
(:func:`validate.engines.pinocchio_model.from_mujoco`), so no quirk of Pinocchio's MJCF
parser can fail a run. The parser still reads the file, as the cross-check does, and
where it reads it otherwise than MuJoCo compiled it (other joints, other bodies) or
refuses it, the run says so, with the cause when one is known (the cross-check's own
texts, :mod:`.bodies`): a model Pinocchio would misread, informing, not deciding.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.stage import Evidence
from validate.crosscheck import bodies
from validate.engines import inertial, mujoco_model, pinocchio_model
from validate.errors import ValidateError

# What every finding ends with: why the run does not depend on the parser.
NOT_USED = (
    "the run's RNEA does not use that reading: it is Pinocchio's algorithm on MuJoCo's "
    "compiled model"
)


def of_run(evidence: Evidence, path: Path) -> tuple[str, ...]:
    """The run's finding on Pinocchio's reading of its file `path`: none when it agrees."""
    s = evidence.plan.states
    found = finding(
        evidence.model, evidence.pin_model, path, (s.theta, s.omega, s.alpha),
        evidence.tau_rnea,
    )  # fmt: skip
    return () if found is None else (found,)


def finding(
    model: mujoco_model.Model,
    compiled: pinocchio_model.Model,
    path: Path,
    states: tuple[FloatArray, FloatArray, FloatArray],
    tau_rnea: FloatArray,
) -> str | None:
    """How Pinocchio's MJCF parser reads `path` otherwise than MuJoCo compiled it, or None
    when its RNEA on `states` is the run's within the cross-check's bound.

    Args:
        model: MuJoCo's compiled model of `path`.
        compiled: The run's Pinocchio model, :func:`pinocchio_model.from_mujoco` of it.
        path: The MJCF file.
        states: q, qd, qdd in MuJoCo's joint order, each shape (n, nv).
        tau_rnea: The run's RNEA (on `compiled`) on those states [N*m], shape (n, nv).
    """
    try:
        parsed = pinocchio_model.load(path, fmt="mjcf", compiled=model)
    except ValidateError as exc:
        why = str(exc).removeprefix(f"Pinocchio cannot read model file {path}: ").rstrip(".")
        return f"Pinocchio's own MJCF parser refuses model file {path}: {why}; {NOT_USED}"
    try:
        joints = pinocchio_model.layout(parsed)
    except ValidateError as exc:
        return f"Pinocchio's own MJCF parser, on model file {path}: {exc}; {NOT_USED}"
    names = list(pinocchio_model.layout(compiled))  # MuJoCo's, in its order
    if sorted(joints) != sorted(names):
        cause = _tree_cause(model, path)
        return (
            f"Pinocchio's own MJCF parser reads model file {path} with joints "
            f"({', '.join(joints) or 'none'}), MuJoCo compiles ({', '.join(names)})"
            f"{f': {cause}' if cause else ''}; {NOT_USED}"
        )
    # Its parser ignores <option gravity> (it keeps (0, 0, -9.81)): given MuJoCo's, as
    # the cross-check aligns it, so the finding is about the bodies and joints it reads.
    tau = pinocchio_model.rnea_by_name(
        parsed, names, *states, gravity=np.array(pinocchio_model.gravity(compiled))
    )
    gap = float(np.abs(tau - tau_rnea).max(initial=0.0))
    scale = float(np.abs(tau_rnea).max(initial=0.0))
    bound = tolerances.crosscheck_tolerance(
        tolerances.CROSSCHECK_ATOL, tolerances.CROSSCHECK_RTOL, scale, two_files=False
    ).value
    if gap <= bound:
        return None
    found = bodies.compare(
        inertial.mujoco_bodies(model),
        inertial.pinocchio_bodies(parsed),
        rtol=tolerances.CROSSCHECK_RTOL,
        mjcf=True,
        gaps=inertial.parser_gaps(path),
    )
    where = "; ".join(d.line() for d in found) or _armature(compiled, parsed, names)
    return (
        f"Pinocchio's own MJCF parser reads model file {path} otherwise than MuJoCo "
        f"compiles it: its RNEA is {gap:.3g} N*m from the run's on the plan's {len(tau)} "
        f"states (bound {bound:.3g} N*m); {where}; {NOT_USED}"
    )


def _tree_cause(model: mujoco_model.Model, path: Path) -> str:
    """Why the parser may read other joints than MuJoCo compiles, when the file says."""
    try:
        text = path.read_text("utf-8")
    except (OSError, UnicodeDecodeError):
        return ""
    causes = []
    if re.search(r"<frame[\s>/]", text):
        causes.append("the file has a <frame>, whose bodies Pinocchio's MJCF parser skips")
    top = inertial.top_level_bodies(model)
    if len(top) > 1:
        causes.append(
            f"the world has {len(top)} bodies ({', '.join(top)}), and Pinocchio's MJCF "
            "parser reads only the first"
        )
    return "; ".join(causes)


def _armature(
    compiled: pinocchio_model.Model, parsed: pinocchio_model.Model, names: list[str]
) -> str:
    """The joints whose rotor inertia the parser reads otherwise, when no body differs."""
    ours = pinocchio_model.armature(compiled, names)
    theirs = pinocchio_model.armature(parsed, names)
    return (
        ", ".join(
            f"joint {name}: armature MuJoCo {a:g}, Pinocchio {b:g} kg*m^2"
            for name, a, b in zip(names, ours, theirs, strict=True)
            if a != b
        )
        or f"no body or armature differs beyond {tolerances.CROSSCHECK_RTOL:g} of its scale"
    )
