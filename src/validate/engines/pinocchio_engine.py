"""Pinocchio adapter: the same MJCF as a Pinocchio model, and RNEA over many states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from validate.arrays import FloatArray
from validate.errors import ValidateError
from validate.terms import DynamicsTerms

# The Pinocchio model's type, for annotations outside the engines.
Model = pin.Model


def load(path: str | Path, *, gravity: FloatArray) -> pin.Model:
    """Builds a Pinocchio model from the MJCF file.

    `buildModelFromMJCF` does not read `<option gravity>` (the model keeps
    (0, 0, -9.81)), so the caller passes MuJoCo's `opt.gravity` and it is copied in.

    Args:
        path: MJCF file, already compiled by MuJoCo.
        gravity: Gravity vector in [m/s^2], shape (3,).

    Raises:
        ValidateError: if Pinocchio cannot parse the file or finds other than 2 joints.
    """
    try:
        model = pin.buildModelFromMJCF(str(path))
    except (RuntimeError, ValueError) as exc:
        raise ValidateError(
            f"Pinocchio cannot read model file {path}: {error_message(exc)}"
        ) from None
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


def rnea(model: pin.Model, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
    """Joint torques by the recursive Newton-Euler algorithm.

    Args:
        model: A model from :func:`load`.
        q, qd, qdd: Joint positions [rad], velocities [rad/s] and accelerations
            [rad/s^2], each shape (n, 2).

    Returns:
        tau in [N*m], shape (n, 2).
    """
    if not (q.shape == qd.shape == qdd.shape) or q.ndim != 2 or q.shape[1] != model.nv:
        raise ValueError(
            f"q, qd, qdd must share shape (n, {model.nv}); got {q.shape}, {qd.shape}, {qdd.shape}"
        )
    data = model.createData()
    return np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(q))])


def dynamics_terms(model: pin.Model, q: FloatArray, qd: FloatArray) -> DynamicsTerms:
    """Mass matrix, velocity terms and gravity by Pinocchio's dedicated algorithms.

    M by `crba` (its upper triangle, mirrored: some versions fill only that), G by
    `computeGeneralizedGravity`, c = `nonLinearEffects` - G (the former includes gravity).

    Args:
        model: A model from :func:`load`.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, 2).

    Returns:
        M [kg*m^2] shape (n, 2, 2); c and G [N*m] shape (n, 2).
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
