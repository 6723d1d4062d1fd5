"""Kinematics of the two-link planar arm, vectorised over time.

Angles follow the book: theta1 is link 1 from the x axis, theta2 is link 2 relative to
link 1, both counter-clockwise; s12 = sin(theta1 + theta2), c12 = cos(theta1 + theta2).
Arrays of states have shape (n, 2): column 0 is joint 1, column 1 is joint 2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.errors import ValidateError

# (2.13) divides by det J = l1 l2 sin(theta2). Within 0.05 rad (2.9 deg) of theta2 = 0
# (stretched) or theta2 = +-pi (folded) joint rates for a given tip speed grow by more
# than 1/sin(0.05) = 20, and a sampled path can cross the singularity between samples:
# such a task is refused rather than simulated.
SINGULARITY_MARGIN_RAD = 0.05


def _check_states(name: str, x: FloatArray) -> FloatArray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2), got {x.shape}")
    return x


def forward(theta: ArrayLike, arm: Arm) -> tuple[FloatArray, FloatArray]:
    """Forward kinematics.

    Args:
        theta: Joint angles [rad], shape (n, 2).
        arm: Link lengths l1, l2 in [m].

    Returns:
        (elbow, tip): positions of joint 2 and of the end effector in [m], shape (n, 2).
    """
    theta = _check_states("theta", np.asarray(theta, dtype=float))
    theta1, theta12 = theta[:, 0], theta[:, 0] + theta[:, 1]
    elbow = arm.l1 * np.stack([np.cos(theta1), np.sin(theta1)], axis=1)
    tip = elbow + arm.l2 * np.stack([np.cos(theta12), np.sin(theta12)], axis=1)
    return elbow, tip


def inverse(
    p: ArrayLike, arm: Arm, *, elbow: str = "pos", t: ArrayLike | None = None
) -> FloatArray:
    """Closed-form inverse kinematics.

    theta2 = +-arccos((x^2 + y^2 - l1^2 - l2^2) / (2 l1 l2)), the principal arccos for
    elbow "pos"; theta1 = atan2(y, x) - atan2(l2 s2, l1 + l2 c2).

    Args:
        p: End-effector positions [m], shape (n, 2).
        arm: Link lengths.
        elbow: "pos" for theta2 >= 0, "neg" for theta2 <= 0.
        t: Sample times [s], shape (n,), used only to say when a refusal happens.

    Returns:
        Joint angles [rad], shape (n, 2).

    Raises:
        ValidateError: when a point is outside the workspace, or within
            SINGULARITY_MARGIN_RAD of theta2 = 0 or +-pi.
    """
    p = _check_states("p", np.asarray(p, dtype=float))
    if elbow not in ("pos", "neg"):
        raise ValidateError(f"elbow must be 'pos' or 'neg', got {elbow!r}")
    times = np.arange(len(p), dtype=float) if t is None else np.asarray(t, dtype=float)
    unit = "s" if t is not None else "(sample index)"
    x, y = p[:, 0], p[:, 1]
    r = np.hypot(x, y)
    outer, inner = arm.l1 + arm.l2, abs(arm.l1 - arm.l2)
    outside = (r > outer) | (r < inner) | ~np.isfinite(r)
    if outside.any():
        k = int(np.argmax(outside))
        raise ValidateError(
            f"target ({x[k]:.4g}, {y[k]:.4g}) is outside the workspace (reach {outer:.4g} m"
            + (f", inner radius {inner:.4g} m" if inner > 0 else "")
            + f") at t = {times[k]:.2f} {unit}; move the path inside it"
        )
    c2 = np.clip((r**2 - arm.l1**2 - arm.l2**2) / (2 * arm.l1 * arm.l2), -1.0, 1.0)
    theta2 = np.arccos(c2) * (1.0 if elbow == "pos" else -1.0)
    distance = np.minimum(np.abs(theta2), np.pi - np.abs(theta2))
    near = distance < SINGULARITY_MARGIN_RAD
    if near.any():
        k = int(np.argmax(near))
        which = "0 (arm stretched)" if abs(theta2[k]) < np.pi / 2 else "+-pi (arm folded)"
        raise ValidateError(
            f"path comes within {distance[k]:.3g} rad of the singularity theta2 = {which} at "
            f"t = {times[k]:.2f} {unit}, point ({x[k]:.4g}, {y[k]:.4g}), where (2.13) cannot be "
            f"inverted; keep theta2 at least {SINGULARITY_MARGIN_RAD} rad away"
        )
    theta1 = np.arctan2(y, x) - np.arctan2(
        arm.l2 * np.sin(theta2), arm.l1 + arm.l2 * np.cos(theta2)
    )
    return np.stack([theta1, theta2], axis=1)


def jacobian(theta: ArrayLike, arm: Arm) -> FloatArray:
    """End-effector Jacobian d(x, y)/d(theta1, theta2), the matrix of (2.13).

    Args:
        theta: Joint angles [rad], shape (n, 2).
        arm: Link lengths.

    Returns:
        Jacobian in [m/rad], shape (n, 2, 2).
    """
    theta = _check_states("theta", np.asarray(theta, dtype=float))
    theta1, theta12 = theta[:, 0], theta[:, 0] + theta[:, 1]
    s1, c1, s12, c12 = np.sin(theta1), np.cos(theta1), np.sin(theta12), np.cos(theta12)
    J = np.empty((len(theta), 2, 2))
    J[:, 0, 0] = -arm.l1 * s1 - arm.l2 * s12
    J[:, 0, 1] = -arm.l2 * s12
    J[:, 1, 0] = arm.l1 * c1 + arm.l2 * c12
    J[:, 1, 1] = arm.l2 * c12
    return J


def joint_rates(theta: ArrayLike, v: ArrayLike, arm: Arm) -> FloatArray:
    """Joint angular velocities omega from the tip velocity, (2.13).

    Args:
        theta: Joint angles [rad], shape (n, 2).
        v: End-effector velocity [m/s], shape (n, 2).
        arm: Link lengths.

    Returns:
        omega [rad/s], shape (n, 2).
    """
    v = _check_states("v", np.asarray(v, dtype=float))
    return np.linalg.solve(jacobian(theta, arm), v[:, :, None])[:, :, 0]


def joint_accelerations(theta: ArrayLike, omega: ArrayLike, a: ArrayLike, arm: Arm) -> FloatArray:
    """Joint angular accelerations alpha from the tip acceleration, (2.14).

    alpha = J^-1 (a + [l1 c1 omega1^2 + l2 c12 (omega1 + omega2)^2,
                       l1 s1 omega1^2 + l2 s12 (omega1 + omega2)^2]).

    Args:
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        a: End-effector acceleration [m/s^2], shape (n, 2).
        arm: Link lengths.

    Returns:
        alpha [rad/s^2], shape (n, 2).
    """
    theta = _check_states("theta", np.asarray(theta, dtype=float))
    omega = _check_states("omega", np.asarray(omega, dtype=float))
    a = _check_states("a", np.asarray(a, dtype=float))
    theta1, theta12 = theta[:, 0], theta[:, 0] + theta[:, 1]
    omega1, omega12 = omega[:, 0], omega[:, 0] + omega[:, 1]
    centripetal = np.stack(
        [
            arm.l1 * np.cos(theta1) * omega1**2 + arm.l2 * np.cos(theta12) * omega12**2,
            arm.l1 * np.sin(theta1) * omega1**2 + arm.l2 * np.sin(theta12) * omega12**2,
        ],
        axis=1,
    )
    return np.linalg.solve(jacobian(theta, arm), (a + centripetal)[:, :, None])[:, :, 0]
