"""Energy balance of a simulated run: the joint torques' work against the change of energy.

The book's arm has no friction, springs or damping, so the work the joint torques do
equals the change of kinetic plus potential energy:

    W(t) = integral_0^t tau . omega dt' = E(t) - E(0),     E = K + V.

The torques the simulator applied are held over each step (see :mod:`validate.simulate`),
so the work over step k is exact: tau_k . (theta_{k+1} - theta_k), with no quadrature
error. What is left of E(t) - E(0) - W(t) is the integrator's error alone, and it has the
integrator's order (fourth for RK4: the held torque makes each step a smooth problem).

E comes two ways: the point-mass formulas with the scenario's parameters,

    K = m1 |v1|^2 / 2 + m2 |v2|^2 / 2,      V = g (m1 y1 + m2 y2),

with v1 = l1 omega1 (-s1, c1) and v2 = J(theta) omega by (2.13); and MuJoCo's own
`data.energy` (flag `mjENBL_ENERGY`) from the model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate import checks, kinematics
from validate.arrays import FloatArray
from validate.jsonable import finite
from validate.scenario import Arm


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
        ctrl: Torque held over each step [N*m], shape (N, 2).
        theta: Joint angles at the step times [rad], shape (N + 1, 2).

    Returns:
        Work done since t = 0 [J], shape (N + 1,).
    """
    if theta.shape != (len(ctrl) + 1, 2):
        raise ValueError(f"theta must have shape ({len(ctrl) + 1}, 2), got {theta.shape}")
    per_step = (ctrl * np.diff(theta, axis=0)).sum(axis=1)
    return np.concatenate([[0.0], np.cumsum(per_step)])


@dataclass(frozen=True)
class EnergyBalance:
    """Work and energy over a run, on the step grid; arrays of shape (n,) in [J].

    Attributes:
        t: Step times [s].
        work: Work of the joint torques since t = 0.
        kinetic, potential: Point-mass energies (scenario's parameters).
        mujoco_kinetic, mujoco_potential: MuJoCo's `data.energy` (model's parameters).
    """

    t: FloatArray
    work: FloatArray
    kinetic: FloatArray
    potential: FloatArray
    mujoco_kinetic: FloatArray
    mujoco_potential: FloatArray

    @property
    def residual_point_mass(self) -> FloatArray:
        """E(t) - E(0) - W(t) by the point-mass formulas [J]."""
        e = self.kinetic + self.potential
        return e - e[0] - self.work

    @property
    def residual_mujoco(self) -> FloatArray:
        """E(t) - E(0) - W(t) by MuJoCo's energy [J]."""
        e = self.mujoco_kinetic + self.mujoco_potential
        return e - e[0] - self.work

    def to_dict(self) -> dict[str, Any]:
        arrays = {
            "t": self.t,
            "work": self.work,
            "kinetic": self.kinetic,
            "potential": self.potential,
            "mujoco_kinetic": self.mujoco_kinetic,
            "mujoco_potential": self.mujoco_potential,
            "residual_point_mass": self.residual_point_mass,
            "residual_mujoco": self.residual_mujoco,
        }
        return {
            "max_residual_point_mass_j": _max_abs(self.residual_point_mass),
            "max_residual_mujoco_j": _max_abs(self.residual_mujoco),
            "series": {k: [finite(x) for x in v.tolist()] for k, v in arrays.items()},
        }


def balance(
    t: FloatArray,
    theta: FloatArray,
    omega: FloatArray,
    ctrl: FloatArray,
    *,
    arm: Arm,
    mujoco_energy: FloatArray,
) -> EnergyBalance:
    """The energy balance of a held-torque run.

    Args:
        t: Step times [s], shape (N + 1,).
        theta, omega: The simulated states [rad], [rad/s], shape (N + 1, 2).
        ctrl: The torque held over each step [N*m], shape (N, 2).
        arm: Parameters of the point-mass energy (the scenario's).
        mujoco_energy: MuJoCo's (potential, kinetic) per state [J], shape (N + 1, 2).
    """
    point_mass = point_mass_energy(theta, omega, arm)
    return EnergyBalance(
        t=t,
        work=work_of_held_torques(ctrl, theta),
        kinetic=point_mass[:, 0],
        potential=point_mass[:, 1],
        mujoco_kinetic=mujoco_energy[:, 1],
        mujoco_potential=mujoco_energy[:, 0],
    )


def _max_abs(x: FloatArray) -> float | None:
    return finite(float(np.abs(x).max()))


def checks_of(result: EnergyBalance, *, dt: float) -> tuple[checks.Check, ...]:
    """Work vs energy change by MuJoCo's energy and by the point-mass formulas.

    Args:
        result: The balance of the run.
        dt: The run's timestep [s] (the bound is fourth order in it).
    """
    scale = float(np.abs(result.work).max())
    tol = checks.energy_tolerance(dt, scale)
    mujoco = np.abs(result.residual_mujoco)
    point_mass = np.abs(result.residual_point_mass)
    found = []
    for source, residual in (("MuJoCo's energy", mujoco), ("point-mass energy", point_mass)):
        k = int(np.argmax(residual))
        detail = (
            f"|E(t) - E(0) - W(t)| largest at t = {result.t[k]:.3f} s, with W up to {scale:.4g} J"
        )
        if residual[k] > tol.value:
            detail += "; " + _why(source, float(np.abs(mujoco).max()), tol.value)
        found.append(checks.energy_balance(source, float(residual[k]), tol, detail=detail))
    return tuple(found)


def _why(source: str, mujoco_residual: float, bound: float) -> str:
    if source == "point-mass energy" and mujoco_residual <= bound:
        return (
            "MuJoCo's own balance holds, so the model's arm is not the scenario's (the "
            "point-mass energy uses the scenario's masses, lengths and g)"
        )
    return (
        "energy appears or vanishes that the book has no term for: a first-order "
        "integrator, passive or constraint forces, or motors that do not apply ctrl"
    )
