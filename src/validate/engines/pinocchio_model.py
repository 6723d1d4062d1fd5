"""Pinocchio adapter: URDF or MJCF as a Pinocchio model; RNEA, M, c and G over many states.

Every `pin.rnea` call of the harness is in this module. Joints are matched to MuJoCo's
by name where the two libraries may order them differently (:func:`rnea_by_name`); a
URDF `continuous` joint is a Pinocchio joint with two coordinates (cos q, sin q) and
one velocity, and is fed from the angle q.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from validate.arm.closed_form import DynamicsTerms
from validate.arrays import FloatArray
from validate.errors import ValidateError

# The Pinocchio model's type, for annotations outside the engines.
Model = pin.Model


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


def load_arm(path: str | Path, *, gravity: FloatArray) -> pin.Model:
    """Builds the two-hinge arm from its MJCF file, with MuJoCo's gravity copied in.

    `buildModelFromMJCF` does not read `<option gravity>` (the model keeps
    (0, 0, -9.81)), so the caller passes MuJoCo's `opt.gravity`.

    Args:
        path: MJCF file, already compiled by MuJoCo.
        gravity: Gravity vector in [m/s^2], shape (3,).

    Raises:
        ValidateError: if Pinocchio cannot parse the file or finds other than 2 joints.
    """
    model = load(Path(path), fmt="mjcf")
    if model.nq != 2 or model.nv != 2:
        raise ValidateError(
            f"Pinocchio reads model file {path} as nq = {model.nq}, nv = {model.nv}, not a "
            "two-hinge arm; it reads only the first top-level body"
        )
    model.gravity.linear = np.asarray(gravity, dtype=float)
    return model


def error_message(exc: Exception) -> str:
    """The one line that says what is wrong, from Pinocchio's multi-line C++ errors."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    if "message:" in lines[:-1]:
        return " ".join(lines[lines.index("message:") + 1 :])
    return lines[0] if lines else type(exc).__name__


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


def rnea(model: pin.Model, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
    """Joint torques by the recursive Newton-Euler algorithm, in Pinocchio's joint order.

    Args:
        model: A model whose coordinates are its velocities (nq = nv: no continuous joint).
        q, qd, qdd: Joint positions [rad], velocities [rad/s] and accelerations
            [rad/s^2], each shape (n, nv).

    Returns:
        tau in [N*m], shape (n, nv).
    """
    if not (q.shape == qd.shape == qdd.shape) or q.ndim != 2 or q.shape[1] != model.nv:
        raise ValueError(
            f"q, qd, qdd must share shape (n, {model.nv}); got {q.shape}, {qd.shape}, {qdd.shape}"
        )
    data = model.createData()
    return np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(q))])


def rnea_by_name(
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
    n = len(q)
    v_index = np.array([where[name].idx_v for name in names])
    # One state per column, as rneaInParallel takes them (Eigen's column-major order).
    pin_q, pin_v, pin_a = np.zeros((work.nq, n)), np.zeros((work.nv, n)), np.zeros((work.nv, n))
    for j, name in enumerate(names):
        spot = where[name]
        if spot.nq == 2:
            pin_q[spot.idx_q], pin_q[spot.idx_q + 1] = np.cos(q[:, j]), np.sin(q[:, j])
        else:
            pin_q[spot.idx_q] = q[:, j]
    pin_v[v_index] = qd.T
    pin_a[v_index] = qdd.T
    # The pool copies the model, so it is built after the edits above. One thread: the
    # states are independent and the result is the same on any number, and RNEA is a few
    # per cent of a cross-check, not worth OpenMP threads spinning beside MuJoCo's loop.
    pool = pin.ModelPool(work, 1)
    tau = np.asarray(pin.rneaInParallel(1, pool, pin_q, pin_v, pin_a))
    # eigenpy returns a matrix of one column as a 1-d array.
    return tau.reshape(work.nv, n)[v_index].T


def dynamics_terms(model: pin.Model, q: FloatArray, qd: FloatArray) -> DynamicsTerms:
    """Mass matrix, velocity terms and gravity by Pinocchio's dedicated algorithms.

    M by `crba` (its upper triangle, mirrored: some versions fill only that), G by
    `computeGeneralizedGravity`, c = `nonLinearEffects` - G (the former includes gravity).

    Args:
        model: A model with nq = nv, e.g. from :func:`load_arm`.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, nv).

    Returns:
        M [kg*m^2] shape (n, nv, nv); c and G [N*m] shape (n, nv).
    """
    if q.shape != qd.shape or q.ndim != 2 or q.shape[1] != model.nv:
        raise ValueError(f"q, qd must share shape (n, {model.nv}); got {q.shape}, {qd.shape}")
    data = model.createData()
    n = len(q)
    mass = np.empty((n, model.nv, model.nv))
    velocity, gravity = np.empty((n, model.nv)), np.empty((n, model.nv))
    for k in range(n):
        upper = np.triu(pin.crba(model, data, q[k]))
        mass[k] = upper + np.triu(upper, 1).T
        gravity[k] = pin.computeGeneralizedGravity(model, data, q[k])
        velocity[k] = pin.nonLinearEffects(model, data, q[k], qd[k]) - gravity[k]
    return DynamicsTerms(mass=mass, velocity=velocity, gravity=gravity)
