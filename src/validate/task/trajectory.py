"""The commanded motion in joint space: path samples -> IK -> (2.13) -> (2.14).

This is the book's Fig. 2-5 procedure, vectorised over time.

theta1 = atan2(y, x) - atan2(l2 s2, l1 + l2 c2) jumps by 2 pi where the end effector
crosses the -x axis, because atan2(y, x) wraps at +-pi there (the second term lies within
(-pi, pi) and is continuous: sin theta2 keeps its sign on a branch). Here theta1 is made
continuous along the path, anchored at the path's start, so the table, the plots, the
simulation's initial state and the torques all see one angle. The torques are 2 pi
periodic in theta1, so this changes no torque.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from validate.arm import kinematics
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.task.path import PathSamples, StraightLinePath


@dataclass(frozen=True)
class JointTrajectory:
    """Joint-space motion that puts the end effector on the path.

    Attributes:
        path: The task-space samples it was computed from.
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        alpha: Joint angular accelerations [rad/s^2], shape (n, 2).
    """

    path: PathSamples
    theta: FloatArray
    omega: FloatArray
    alpha: FloatArray

    @property
    def t(self) -> FloatArray:
        """Sample times [s], shape (n,)."""
        return self.path.t


def sample(
    path: StraightLinePath, arm: Arm, *, elbow: str, t: ArrayLike, side: ArrayLike = 1
) -> JointTrajectory:
    """Samples the path and solves the inverse kinematics problem at each time.

    Args:
        path: The straight-line task.
        arm: Link lengths (masses and g are not used).
        elbow: "pos" (theta2 >= 0) or "neg".
        t: Times [s], shape (n,).
        side: -1 or +1: which one-sided acceleration to take at a switch time.

    Raises:
        ValidateError: when a sample is outside the workspace or near a singularity.
    """
    samples = path.sample(t, side)
    theta = kinematics.inverse(samples.p, arm, elbow=elbow, t=samples.t)
    theta = _continuous_theta1(theta, samples.p, path.start)
    omega = kinematics.joint_rates(theta, samples.v, arm)
    alpha = kinematics.joint_accelerations(theta, omega, samples.a, arm)
    return JointTrajectory(path=samples, theta=theta, omega=omega, alpha=alpha)


def _continuous_theta1(theta: FloatArray, p: FloatArray, start: FloatArray) -> FloatArray:
    """theta1 continuous along the segment from `start`, anchored at its IK there.

    The polar angle of the tip, followed continuously from the start A, is
    atan2(A_y, A_x) + atan2(A x p, A . p): the second term is the signed angle from A to
    p, within (-pi, pi) because a feasible segment never passes through joint 1 (there
    theta2 = +-pi, refused). It differs from the wrapped atan2(y, x) that
    :func:`validate.arm.kinematics.inverse` used by a whole number of turns, which is added
    to theta1. This depends on each sample's point alone, not on the time grid or its
    spacing, so every grid (table, steps, midpoints, RK4 stages) sees the same theta1(t).

    Args:
        theta: Joint angles from the inverse kinematics [rad], shape (n, 2).
        p: End-effector positions [m], shape (n, 2).
        start: The segment's start A [m], shape (2,).

    Returns:
        The same angles with theta1 shifted by whole turns [rad], shape (n, 2).
    """
    x, y = p[:, 0], p[:, 1]
    followed = np.arctan2(start[1], start[0]) + np.arctan2(
        start[0] * y - start[1] * x, start[0] * x + start[1] * y
    )
    turns = np.round((followed - np.arctan2(y, x)) / (2 * np.pi))
    out = theta.copy()
    out[:, 0] += 2 * np.pi * turns
    return out
