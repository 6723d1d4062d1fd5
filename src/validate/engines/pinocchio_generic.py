"""Pinocchio adapter for any model with 1-dof joints (URDF or MJCF): the cross-check's.

Joints are matched to MuJoCo's by name, never by position: the two libraries may
order them differently. A URDF `continuous` joint is a Pinocchio joint with two
coordinates (cos q, sin q) and one velocity; it is fed from the angle q.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from validate.arrays import FloatArray
from validate.engines.pinocchio_engine import error_message
from validate.errors import ValidateError


@dataclass(frozen=True)
class Layout:
    """Where a named joint's coordinates sit in Pinocchio's q and v."""

    idx_q: int
    idx_v: int
    nq: int


def load(path: Path, *, fmt: str) -> pin.Model:
    """Builds a Pinocchio model from a URDF ("urdf") or MJCF ("mjcf") file.

    The model keeps the gravity Pinocchio gives it: URDF has no gravity and
    `buildModelFromMJCF` ignores `<option gravity>`, so both start at (0, 0, -9.81).

    Raises:
        ValidateError: Pinocchio cannot read the file.
    """
    build = pin.buildModelFromUrdf if fmt == "urdf" else pin.buildModelFromMJCF
    try:
        return build(str(path))
    except (RuntimeError, ValueError) as exc:
        raise ValidateError(
            f"Pinocchio cannot read model file {path}: {error_message(exc)}"
        ) from None


def layout(model: pin.Model) -> dict[str, Layout]:
    """Joint name -> its coordinates, for every joint but the universe.

    Raises:
        ValidateError: a joint with more than one degree of freedom.
    """
    found = {}
    for name, joint in zip(list(model.names)[1:], list(model.joints)[1:], strict=True):
        if joint.nv != 1 or joint.nq not in (1, 2):
            raise ValidateError(
                f"Pinocchio reads joint {name!r} as {joint.shortname()} with {joint.nv} "
                "degrees of freedom; the cross-check takes 1-dof joints only"
            )
        found[name] = Layout(idx_q=joint.idx_q, idx_v=joint.idx_v, nq=joint.nq)
    return found


def gravity(model: pin.Model) -> tuple[float, float, float]:
    """The model's gravity vector in [m/s^2]."""
    g = np.asarray(model.gravity.linear, dtype=float)
    return (float(g[0]), float(g[1]), float(g[2]))


def armature(model: pin.Model, names: Sequence[str]) -> FloatArray:
    """Rotor inertia per named joint, in the order of `names`, shape (len(names),)."""
    where = layout(model)
    return np.array([float(model.armature[where[name].idx_v]) for name in names])


def rnea(
    model: pin.Model,
    names: Sequence[str],
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    *,
    zero_armature: bool = False,
    gravity: FloatArray | None = None,
) -> FloatArray:
    """RNEA torques with states and results in the order of `names` (MuJoCo's).

    Args:
        model: From :func:`load`; not changed.
        names: Joint names, one per column of q.
        q, qd, qdd: Joint positions, velocities, accelerations, shape (n, len(names)).
        zero_armature: Evaluate with the rotor inertias set to zero.
        gravity: Evaluate with this gravity vector [m/s^2], shape (3,), instead of the
            model's.

    Returns:
        tau in [N*m] (or [N]), shape (n, len(names)).
    """
    where = layout(model)
    if sorted(where) != sorted(names) or model.nv != len(names):
        raise ValueError(f"names {list(names)} are not Pinocchio's joints {sorted(where)}")
    work = model.copy()
    if zero_armature:
        work.armature[:] = 0.0
    if gravity is not None:
        work.gravity.linear = np.asarray(gravity, dtype=float)
    data = work.createData()
    v_index = np.array([where[name].idx_v for name in names])
    tau = np.empty((len(q), len(names)))
    pin_q, pin_v, pin_a = np.zeros(work.nq), np.zeros(work.nv), np.zeros(work.nv)
    for k in range(len(q)):
        for j, name in enumerate(names):
            spot = where[name]
            if spot.nq == 2:
                pin_q[spot.idx_q : spot.idx_q + 2] = (np.cos(q[k, j]), np.sin(q[k, j]))
            else:
                pin_q[spot.idx_q] = q[k, j]
        pin_v[v_index] = qd[k]
        pin_a[v_index] = qdd[k]
        tau[k] = pin.rnea(work, data, pin_q, pin_v, pin_a)[v_index]
    return tau
