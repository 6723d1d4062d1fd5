"""The book's closed-form joint torques, (3.14) and (3.21), and their named parts.

    tau2 = m2 l1 l2 c2 alpha1 + m2 l1 l2 s2 omega1^2 + m2 l2^2 (alpha1 + alpha2)
           + m2 g l2 c12                                                        (3.14)

    tau1 = m2 l2^2 (alpha1 + alpha2) + m2 l1 l2 c2 (2 alpha1 + alpha2)
           + (m1 + m2) l1^2 alpha1 - m2 l1 l2 s2 omega2^2 - 2 m2 l1 l2 s2 omega1 omega2
           + (m1 + m2) g l1 c1 + m2 g l2 c12                                    (3.21)

The book names the parts: terms in alpha are *accelerating*, terms in a squared rate
*centrifugal*, the term in omega1 omega2 *Coriolis*, the terms in g *gravitational*.

Regrouped, the same torques are tau = M(theta) alpha + c(theta, omega) + G(theta):

    M11 = (m1 + m2) l1^2 + m2 l2^2 + 2 m2 l1 l2 c2     M12 = M21 = m2 l2^2 + m2 l1 l2 c2
    M22 = m2 l2^2
    c1 = -m2 l1 l2 s2 (omega2^2 + 2 omega1 omega2)      c2 = m2 l1 l2 s2 omega1^2
    G1 = (m1 + m2) g l1 c1 + m2 g l2 c12                G2 = m2 g l2 c12
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from validate.arm.params import Arm
from validate.arrays import FloatArray

PART_NAMES = ("accelerating", "centrifugal", "coriolis", "gravitational")


@dataclass(frozen=True)
class TorqueParts:
    """Joint torques split as the book names them; each array in [N*m], shape (n, 2).

    Column 0 is tau1 (3.21), column 1 is tau2 (3.14). The four parts add up to `total`.
    """

    accelerating: FloatArray
    centrifugal: FloatArray
    coriolis: FloatArray
    gravitational: FloatArray

    @property
    def total(self) -> FloatArray:
        return self.accelerating + self.centrifugal + self.coriolis + self.gravitational


def torques(theta: ArrayLike, omega: ArrayLike, alpha: ArrayLike, arm: Arm) -> TorqueParts:
    """Joint torques of the point-mass arm by (3.14) and (3.21).

    Args:
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        alpha: Joint angular accelerations [rad/s^2], shape (n, 2).
        arm: Lengths [m], masses [kg] and g [m/s^2].

    Returns:
        The torques and their named parts.
    """
    theta, omega, alpha = (np.asarray(x, dtype=float) for x in (theta, omega, alpha))
    for name, x in (("theta", theta), ("omega", omega), ("alpha", alpha)):
        if x.ndim != 2 or x.shape[1] != 2 or x.shape != theta.shape:
            raise ValueError(f"{name} must have shape {theta.shape} = (n, 2), got {x.shape}")
    l1, l2, m1, m2, g = arm.l1, arm.l2, arm.m1, arm.m2, arm.g
    theta1, theta2 = theta[:, 0], theta[:, 1]
    omega1, omega2 = omega[:, 0], omega[:, 1]
    alpha1, alpha2 = alpha[:, 0], alpha[:, 1]
    s2, c2 = np.sin(theta2), np.cos(theta2)
    c1, c12 = np.cos(theta1), np.cos(theta1 + theta2)
    zero = np.zeros_like(theta1)

    # (3.14), joint 2.
    accelerating2 = m2 * l1 * l2 * c2 * alpha1 + m2 * l2**2 * (alpha1 + alpha2)
    centrifugal2 = m2 * l1 * l2 * s2 * omega1**2
    gravitational2 = m2 * g * l2 * c12

    # (3.21), joint 1.
    accelerating1 = (
        m2 * l2**2 * (alpha1 + alpha2)
        + m2 * l1 * l2 * c2 * (2 * alpha1 + alpha2)
        + (m1 + m2) * l1**2 * alpha1
    )
    centrifugal1 = -m2 * l1 * l2 * s2 * omega2**2
    coriolis1 = -2 * m2 * l1 * l2 * s2 * omega1 * omega2
    gravitational1 = (m1 + m2) * g * l1 * c1 + m2 * g * l2 * c12

    return TorqueParts(
        accelerating=np.stack([accelerating1, accelerating2], axis=1),
        centrifugal=np.stack([centrifugal1, centrifugal2], axis=1),
        coriolis=np.stack([coriolis1, zero], axis=1),
        gravitational=np.stack([gravitational1, gravitational2], axis=1),
    )


@dataclass(frozen=True)
class DynamicsTerms:
    """tau = M(q) qdd + c(q, qd) + G(q), evaluated state by state.

    Attributes:
        mass: Joint-space mass matrix M [kg*m^2], shape (n, 2, 2).
        velocity: Centrifugal and Coriolis torques c [N*m], shape (n, 2).
        gravity: Gravitational torques G [N*m], shape (n, 2).
    """

    mass: FloatArray
    velocity: FloatArray
    gravity: FloatArray


def terms(theta: FloatArray, omega: FloatArray, arm: Arm) -> DynamicsTerms:
    """M, c and G regrouped from the book's (3.14)/(3.21).

    Not typed again: column j of M is the accelerating part at alpha = the j-th unit
    vector, c the centrifugal plus Coriolis parts, G the gravitational part.

    Args:
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        arm: The parameters to evaluate them with.
    """
    zero = np.zeros_like(theta)
    columns = []
    for j in range(2):
        unit = np.zeros_like(theta)
        unit[:, j] = 1.0
        columns.append(torques(theta, zero, unit, arm).accelerating)
    parts = torques(theta, omega, zero, arm)
    return DynamicsTerms(
        mass=np.stack(columns, axis=2),
        velocity=parts.centrifugal + parts.coriolis,
        gravity=parts.gravitational,
    )
