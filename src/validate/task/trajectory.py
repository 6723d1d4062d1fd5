"""The commanded motion in joint space: path samples -> IK -> (2.13) -> (2.14).

This is the book's Fig. 2-5 procedure, vectorised over time.
"""

from __future__ import annotations

from dataclasses import dataclass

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
    omega = kinematics.joint_rates(theta, samples.v, arm)
    alpha = kinematics.joint_accelerations(theta, omega, samples.a, arm)
    return JointTrajectory(path=samples, theta=theta, omega=omega, alpha=alpha)
