"""Energy of the point-mass arm and the work of held joint torques.

The book's arm has no friction, springs or damping, so the work the joint torques do
equals the change of kinetic plus potential energy:

    W(t) = integral_0^t tau . omega dt' = E(t) - E(0),     E = K + V.

The torques the simulator applied are held over each step (see :mod:`validate.task.plan`),
so the work over step k is exact: tau_k . (theta_{k+1} - theta_k), with no quadrature
error. What is left of E(t) - E(0) - W(t) is the integrator's error alone, and it has the
integrator's order (fourth for RK4: the held torque makes each step a smooth problem).

E comes two ways: the point-mass formulas with the scenario's parameters,

    K = m1 |v1|^2 / 2 + m2 |v2|^2 / 2,      V = g (m1 y1 + m2 y2),

with v1 = l1 omega1 (-s1, c1) and v2 = J(theta) omega by (2.13); and MuJoCo's own
`data.energy` (flag `mjENBL_ENERGY`) from the model.
"""

from __future__ import annotations

import numpy as np

from validate.arm import kinematics
from validate.arm.params import Arm
from validate.arrays import FloatArray


def point_mass_energy(theta: FloatArray, omega: FloatArray, arm: Arm) -> FloatArray:
    """Kinetic and potential energy of the two point masses.

    Args:
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        arm: Lengths, masses and g.

    Returns:
        (kinetic, potential) per state in [J], shape (n, 2); V = 0 at y = 0.
    """
    elbow, tip = kinematics.forward(theta, arm)
    theta1 = theta[:, 0]
    v1 = arm.l1 * omega[:, :1] * np.stack([-np.sin(theta1), np.cos(theta1)], axis=1)
    v2 = (kinematics.jacobian(theta, arm) @ omega[:, :, None])[:, :, 0]
    kinetic = 0.5 * arm.m1 * (v1**2).sum(axis=1) + 0.5 * arm.m2 * (v2**2).sum(axis=1)
    potential = arm.g * (arm.m1 * elbow[:, 1] + arm.m2 * tip[:, 1])
    return np.stack([kinetic, potential], axis=1)


def work_of_held_torques(ctrl: FloatArray, theta: FloatArray) -> FloatArray:
    """W(t_k) = sum over earlier steps of tau_j . (theta_{j+1} - theta_j), exact for held tau.

    Args:
        ctrl: Torque held over each step [N*m], shape (N, nv) (nv = 2 for the book's arm).
        theta: Joint angles at the step times [rad], shape (N + 1, nv).

    Returns:
        Work done since t = 0 [J], shape (N + 1,).
    """
    if ctrl.ndim != 2 or theta.shape != (len(ctrl) + 1, ctrl.shape[1]):
        raise ValueError(
            f"theta must have shape ({len(ctrl) + 1}, {ctrl.shape[-1]}), got {theta.shape}"
        )
    per_step = (ctrl * np.diff(theta, axis=0)).sum(axis=1)
    return np.concatenate([[0.0], np.cumsum(per_step)])
