"""Energy balance of a simulated run: the joint torques' work against the change of energy.

W(t) = E(t) - E(0) for the book's arm (no friction, springs or damping); the work of the
held torques and the point-mass energy are :mod:`validate.arm.energy`, MuJoCo's energy
comes from `data.energy`. What is left of E(t) - E(0) - W(t) is the integrator's error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.arm.energy import point_mass_energy, work_of_held_torques
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.engines import mujoco_model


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

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`validate.results.jsonable`)."""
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
            "max_residual_point_mass_j": float(np.abs(self.residual_point_mass).max()),
            "max_residual_mujoco_j": float(np.abs(self.residual_mujoco).max()),
            "series": arrays,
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


def checks_of(result: EnergyBalance, *, dt: float) -> tuple[Check, ...]:
    """Work vs energy change by MuJoCo's energy and by the point-mass formulas.

    Args:
        result: The balance of the run.
        dt: The run's timestep [s] (the bound is fourth order in it).
    """
    scale = float(np.abs(result.work).max())
    tol = tolerances.energy_tolerance(dt, scale)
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
        found.append(energy_balance(source, float(residual[k]), tol, detail=detail))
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


def energy_balance(source: str, value: float, tol: Tolerance, *, detail: str) -> Check:
    """Work of the joint torques against the change of energy by `source`."""
    return make_check(
        CheckId.ENERGY_MUJOCO if source == "MuJoCo's energy" else CheckId.ENERGY_POINT_MASS,
        value,
        tol,
        meaning=f"the work of the joint torques equals the change of kinetic plus potential "
        f"energy ({source}) over the run",
        detail=detail,
    )


class EnergyStage(Stage):
    """The work of the held torques against the change of energy, MuJoCo's and the book's."""

    field = "energy"

    def run(self, evidence: Evidence) -> EnergyBalance:
        run = evidence.rollout
        return balance(
            run.t, run.qpos, run.qvel, evidence.plan.controls.ctrl, arm=evidence.scenario.arm,
            mujoco_energy=mujoco_model.energies(evidence.model, run.qpos, run.qvel),
        )  # fmt: skip

    def checks(self, result: EnergyBalance, evidence: Evidence) -> tuple[Check, ...]:
        return checks_of(result, dt=evidence.plan.dt)
