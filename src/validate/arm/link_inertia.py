"""Closed-form dynamics of a two-link planar arm with distributed link inertia.

The generalisation of the book's (3.14) and (3.21) from point masses to rigid links:
link i has mass m_i, centre of mass (COM) at a_i in its own frame (link 1's frame has
its x axis from joint 1 towards joint 2; link 2's frame coincides with it at
theta2 = 0), and moment of inertia I_i about the joint axis through its COM. Write
a_i = lc_i (cos delta_i, sin delta_i). With T = 1/2 sum (m_i |v_ci|^2 + I_i w_i^2),
w1 = omega1, w2 = omega1 + omega2, Lagrange's equations give

    M11 = I1 + m1 lc1^2 + I2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos(theta2 + delta2))
    M12 = M21 = I2 + m2 (lc2^2 + l1 lc2 cos(theta2 + delta2))
    M22 = I2 + m2 lc2^2
    h   = m2 l1 lc2 sin(theta2 + delta2)

    tau1 = M11 alpha1 + M12 alpha2 - h omega2^2 - 2 h omega1 omega2 + G1
    tau2 = M12 alpha1 + M22 alpha2 + h omega1^2 + G2

with G = dV/dtheta the gravitational torques of V = -sum m_i gvec . r_ci, gvec the
gravity vector in the plane of motion. For the book's arm (lc1 = l1, lc2 = l2,
delta = 0, I = 0, gvec = (0, -g)) these are (3.21) and (3.14) term by term:
accelerating, centrifugal, Coriolis, gravitational. Only the inertia about the hinge
axis enters: the joint torque is the axial component of the moment, and for rotation
about a fixed axis n, n . (w x I w) = 0.

Joint terms that a simulator model adds, each a named part: rotor inertia (armature)
alpha_j, viscous damping b_j omega_j and springs k_j (theta_j - theta_ref,j).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from validate.arrays import FloatArray

PART_NAMES = (
    "accelerating", "centrifugal", "coriolis", "gravitational", "armature", "damping", "spring",
)  # fmt: skip
RIGID_PARTS = PART_NAMES[:4]


@dataclass(frozen=True)
class PlanarTwoLink:
    """A two-link arm moving in a plane, read from a model at theta = 0.

    Attributes:
        l1: Distance from joint 1 to joint 2 in the plane in [m].
        m1, m2: Link masses in [kg].
        a1: COM of link 1 from joint 1 in link 1's frame in [m], shape (2,).
        a2: COM of link 2 from joint 2 in link 2's frame in [m], shape (2,).
        I1, I2: Moments of inertia about the hinge axis through each COM in [kg*m^2].
        gravity: Gravity in the plane, in link 1's frame at theta = 0, [m/s^2], shape (2,).
        armature: Rotor inertia per joint in [kg*m^2], shape (2,).
        damping: Viscous damping per joint in [N*m*s/rad], shape (2,).
        stiffness: Spring stiffness per joint in [N*m/rad], shape (2,).
        spring_ref: Spring rest angle per joint in [rad], shape (2,).
    """

    l1: float
    m1: float
    m2: float
    a1: tuple[float, float]
    a2: tuple[float, float]
    I1: float
    I2: float
    gravity: tuple[float, float]
    armature: tuple[float, float] = (0.0, 0.0)
    damping: tuple[float, float] = (0.0, 0.0)
    stiffness: tuple[float, float] = (0.0, 0.0)
    spring_ref: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class LinkTorques:
    """Joint torques split into named parts; each array in [N*m], shape (n, 2)."""

    accelerating: FloatArray
    centrifugal: FloatArray
    coriolis: FloatArray
    gravitational: FloatArray
    armature: FloatArray
    damping: FloatArray
    spring: FloatArray

    @property
    def rigid(self) -> FloatArray:
        """The rigid-body torques (what RNEA computes without armature)."""
        return self.accelerating + self.centrifugal + self.coriolis + self.gravitational

    @property
    def total(self) -> FloatArray:
        """Rigid body plus every joint term (what mj_inverse computes without constraints)."""
        return self.rigid + self.armature + self.damping + self.spring


def torques(
    theta: ArrayLike, omega: ArrayLike, alpha: ArrayLike, arm: PlanarTwoLink
) -> LinkTorques:
    """Joint torques of the two-link arm with link inertias.

    Args:
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        alpha: Joint angular accelerations [rad/s^2], shape (n, 2).
        arm: The arm's inertial parameters and joint terms.

    Returns:
        The torques and their named parts.
    """
    theta, omega, alpha = (np.asarray(x, dtype=float) for x in (theta, omega, alpha))
    for name, x in (("theta", theta), ("omega", omega), ("alpha", alpha)):
        if x.ndim != 2 or x.shape[1] != 2 or x.shape != theta.shape:
            raise ValueError(f"{name} must have shape {theta.shape} = (n, 2), got {x.shape}")
    l1, m1, m2, I1, I2 = arm.l1, arm.m1, arm.m2, arm.I1, arm.I2
    lc1, delta1 = float(np.hypot(*arm.a1)), float(np.arctan2(arm.a1[1], arm.a1[0]))
    lc2, delta2 = float(np.hypot(*arm.a2)), float(np.arctan2(arm.a2[1], arm.a2[0]))
    gx, gy = arm.gravity
    theta1, theta2 = theta[:, 0], theta[:, 1]
    omega1, omega2 = omega[:, 0], omega[:, 1]
    alpha1, alpha2 = alpha[:, 0], alpha[:, 1]
    c2d, s2d = np.cos(theta2 + delta2), np.sin(theta2 + delta2)

    M11 = I1 + m1 * lc1**2 + I2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2d)
    M12 = I2 + m2 * (lc2**2 + l1 * lc2 * c2d)
    M22 = I2 + m2 * lc2**2
    h = m2 * l1 * lc2 * s2d
    zero = np.zeros_like(theta1)

    # d r_c / d theta for each COM, (x, y) components: the lever arms of gravity.
    phi1, phi2 = theta1 + delta1, theta1 + theta2 + delta2
    dr1 = lc1 * np.stack([-np.sin(phi1), np.cos(phi1)], axis=1)
    dr2_dtheta2 = lc2 * np.stack([-np.sin(phi2), np.cos(phi2)], axis=1)
    dr2_dtheta1 = l1 * np.stack([-np.sin(theta1), np.cos(theta1)], axis=1) + dr2_dtheta2
    g = np.array([gx, gy])
    G1 = -(m1 * dr1 @ g + m2 * dr2_dtheta1 @ g)
    G2 = -(m2 * dr2_dtheta2 @ g)

    def joints(coef: tuple[float, float], x: FloatArray) -> FloatArray:
        return np.asarray(coef, dtype=float)[None, :] * x

    return LinkTorques(
        accelerating=np.stack([M11 * alpha1 + M12 * alpha2, M12 * alpha1 + M22 * alpha2], axis=1),
        centrifugal=np.stack([-h * omega2**2, h * omega1**2], axis=1),
        coriolis=np.stack([-2 * h * omega1 * omega2, zero], axis=1),
        gravitational=np.stack([G1, G2], axis=1),
        armature=joints(arm.armature, alpha),
        damping=joints(arm.damping, omega),
        spring=joints(arm.stiffness, theta - np.asarray(arm.spring_ref, dtype=float)[None, :]),
    )
