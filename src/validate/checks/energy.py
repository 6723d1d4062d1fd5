"""Energy balance of a simulated run: the joint torques' work against the change of energy.

W(t) = E(t) - E(0) for the book's arm (no friction, springs or damping); the work of the
held torques and the point-mass energy are :mod:`validate.arm.energy`, MuJoCo's energy
comes from `data.energy`. What is left of E(t) - E(0) - W(t) is the integrator's error.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.arm.energy import point_mass_energy, work_of_held_torques
from validate.arm.params import Arm
from validate.arrays import Decimation, FloatArray, decimation
from validate.checks import conditioning, tolerances, tolerances_float32, verification
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.verification import Refinement
from validate.engines import mujoco_model, mujoco_sim

# The second energy each balance is checked by, besides MuJoCo's: the book's point-mass
# formulas for the book's arm; for a robot (`track`), Pinocchio's energy of its URDF.
POINT_MASS = "point-mass energy"
PINOCCHIO = "Pinocchio's energy"


@dataclass(frozen=True)
class EnergyBalance:
    """Work and energy over a run, on the step grid; arrays of shape (n,) in [J].

    Attributes:
        t: Step times [s].
        work: Work of the joint torques since t = 0.
        kinetic, potential: Point-mass energies (scenario's parameters).
        mujoco_kinetic, mujoco_potential: MuJoCo's `data.energy` (model's parameters).
        refinements: Each residual (MuJoCo's energy, then the point-mass energy) at dt/2
            and dt/4 too, with its observed order and its extrapolation to dt -> 0.
    """

    t: FloatArray
    work: FloatArray
    kinetic: FloatArray
    potential: FloatArray
    mujoco_kinetic: FloatArray
    mujoco_potential: FloatArray
    refinements: tuple[Refinement, ...] = ()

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

    @classmethod
    def of_run(
        cls,
        t: FloatArray,
        qpos: FloatArray,
        ctrl: FloatArray,
        *,
        mujoco_energy: FloatArray,
        reference_energy: FloatArray,
        every: int = 1,
        dissipated: FloatArray | None = None,
    ) -> EnergyBalance:
        """The balance of a held-torque run at every `every`-th state, any number of joints.

        Args:
            t: Step times [s], shape (N + 1,).
            qpos: The simulated joint positions, shape (N + 1, nv).
            ctrl: The torque held over each step [N*m], shape (N, nv).
            mujoco_energy, reference_energy: (potential, kinetic) at the kept states [J],
                shape (N // every + 1, 2): MuJoCo's, and the second computation's.
            every: Keep states 0, every, 2 every, ... (N a multiple of it).
            dissipated: The energy joint damping took out since t = 0 [J], shape (N + 1,)
                (:func:`validate.engines.mujoco_robot.dissipated`); W is then the work of
                the torques and the dampers together. None: an undamped model.
        """
        kept = slice(None, None, every)
        return cls(
            t=t[kept],
            work=(work_of_held_torques(ctrl, qpos) - (0.0 if dissipated is None else dissipated))[
                kept
            ],
            kinetic=reference_energy[:, 1],
            potential=reference_energy[:, 0],
            mujoco_kinetic=mujoco_energy[:, 1],
            mujoco_potential=mujoco_energy[:, 0],
        )

    def arrays(self) -> dict[str, FloatArray]:
        """Every series, full length, by the name the JSON and the .npz give it."""
        return {
            "t": self.t,
            "work": self.work,
            "kinetic": self.kinetic,
            "potential": self.potential,
            "mujoco_kinetic": self.mujoco_kinetic,
            "mujoco_potential": self.mujoco_potential,
            "residual_point_mass": self.residual_point_mass,
            "residual_mujoco": self.residual_mujoco,
        }

    def decimation(self) -> Decimation:
        """The rows the JSON and the figure keep: at most arrays.MAX_ROWS, each series'
        extremes among them, so the maxima below are those of the rows written."""
        return decimation(len(self.t), list(self.arrays().values()))

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`validate.results.jsonable`)."""
        kept = self.decimation()
        return {
            "max_residual_point_mass_j": float(np.abs(self.residual_point_mass).max()),
            "max_residual_mujoco_j": float(np.abs(self.residual_mujoco).max()),
            "series": {
                "decimation": kept,
                **{name: v[kept.index] for name, v in self.arrays().items()},
            },
            "refinements": self.refinements,
        }


def balance(
    t: FloatArray,
    theta: FloatArray,
    omega: FloatArray,
    ctrl: FloatArray,
    *,
    arm: Arm,
    mujoco_energy: FloatArray,
    every: int = 1,
) -> EnergyBalance:
    """The energy balance of a held-torque run, at every `every`-th state.

    The work sums every step; the energies are needed only at the states kept (a rerun
    at dt/k is compared with the run at its every k-th state). Each kept value is the
    one of the balance at every state, to the bit: the same operations on the same rows.

    Args:
        t: Step times [s], shape (N + 1,).
        theta, omega: The simulated states [rad], [rad/s], shape (N + 1, 2).
        ctrl: The torque held over each step [N*m], shape (N, 2).
        arm: Parameters of the point-mass energy (the scenario's).
        mujoco_energy: MuJoCo's (potential, kinetic) at the kept states [J], shape
            (N // every + 1, 2).
        every: Keep states 0, every, 2 every, ... (N a multiple of it).
    """
    kept = slice(None, None, every)
    # (kinetic, potential) reversed to MuJoCo's (potential, kinetic), as of_run takes them.
    point_mass = point_mass_energy(theta[kept], omega[kept], arm)[:, ::-1]
    return EnergyBalance.of_run(
        t, theta, ctrl, mujoco_energy=mujoco_energy, reference_energy=point_mass, every=every
    )


def checks_of(
    result: EnergyBalance,
    *,
    float32: bool = False,
    energy_scale: float = 0.0,
    reference: str = POINT_MASS,
    allowance: float = 0.0,
) -> tuple[Check, ...]:
    """Work vs energy change by MuJoCo's energy and by the point-mass formulas, and
    whether the residuals are the integrator's (they shrink at its order and vanish as
    dt -> 0).

    Args:
        result: The balance of the run, with its refinements.
        float32: Whether the run is MuJoCo Warp's (float32 states): the balance then
            takes float32's round-off floor.
        energy_scale: The energies' own magnitude along the planned motion [J]
            (:func:`validate.checks.conditioning.energy_scale`); float64's floor is of the
            larger of it and max |W|.
        reference: What the balance's second energy is: POINT_MASS or PINOCCHIO.
        allowance: What may remain of the second energy's residual as dt -> 0 because it
            is another file's energy, alike within written precision [J] (0: one model).
    """
    scale = float(np.abs(result.work).max())
    steps = len(result.t) - 1
    tol = (
        tolerances_float32.float32_energy_tolerance(scale, steps, energy_scale)
        if float32
        else tolerances.energy_tolerance(scale, steps, energy_scale)
    )
    mujoco = np.abs(result.residual_mujoco)
    point_mass = np.abs(result.residual_point_mass)
    found = []
    sources = (("MuJoCo's energy", mujoco), (reference, point_mass))
    for k_source, (source, residual) in enumerate(sources):
        k = int(np.argmax(residual))
        detail = (
            f"|E(t) - E(0) - W(t)| largest at t = {result.t[k]:.3f} s, with W up to {scale:.4g} J"
        )
        refined = result.refinements[k_source] if result.refinements else None
        # The integrator's residual vanishes as dt -> 0 and its reruns differ by more than
        # round-off (runs within it show no integrator's error).
        vanishing = refined is not None and _vanishes(refined)
        fails = bool(residual[k] > tol.value)
        cause = ""
        if refined is not None and vanishing and _all_within_floor(refined) and (float32 or fails):
            detail += "; " + _at_floor(refined.floor, float32, fails)
        elif fails:
            if vanishing:
                detail += (
                    "; the residual is the integrator's (it vanishes as dt -> 0): a smaller dt "
                    "or a higher-order integrator meets the tolerance"
                )
                cause = "the integrator's error: the residual vanishes as dt -> 0"
            else:
                detail += "; " + _why(source, float(np.abs(mujoco).max()), tol.value)
        found.append(energy_balance(source, float(residual[k]), tol, detail=detail, cause=cause))
    if result.refinements:
        mujoco_refined = result.refinements[0]
        found.append(verification.order_check(CheckId.ENERGY_ORDER, mujoco_refined))
        # Both residuals must vanish: the worse of the two speaks for them.
        vanish = [
            verification.vanishes_check(CheckId.ENERGY_VANISHES, r, allowance=a)
            for r, a in zip(result.refinements, (0.0, allowance), strict=True)
        ]
        found.append(max(vanish, key=lambda c: c.value / c.tolerance if c.tolerance else math.inf))
    return tuple(found)


def _vanishes(r: Refinement) -> bool:
    """Whether what remains of `r` extrapolated to dt -> 0 is within its bound."""
    bound = tolerances.extrapolation_tolerance(r.errors[0], r.floor, r.unit)
    return r.extrapolated <= bound.value


def _all_within_floor(r: Refinement) -> bool:
    """Whether all three runs differ by no more than the round-off floor: only then is the
    residual at it (one close pair may be a coarse run above it and two at it)."""
    return max(r.differences) <= r.floor


def _at_floor(floor: float, float32: bool, fails: bool) -> str:
    """What a residual whose reruns differ by round-off is: on Warp float32's floor (its
    errors stop shrinking there); on float64 too small a change to call it anyone's."""
    differ = f"the runs at dt, dt/2 and dt/4 differ by no more than {floor:.3g} J"
    if not float32:
        return (
            f"{differ}, the round-off floor: too little to tell the integrator's error from "
            "round-off"
        )
    said = (
        "the residual is within float32's round-off floor (MuJoCo Warp's state is float32): "
        f"{differ}, so the integrator's error cannot be told from round-off"
    )
    if fails:
        said += ": refining dt does not shrink it on Warp; --engine mujoco (float64) may"
    return said


def _why(source: str, mujoco_residual: float, bound: float) -> str:
    if source == POINT_MASS and mujoco_residual <= bound:
        return (
            "MuJoCo's own balance holds, so the model's arm is not the scenario's (the "
            "point-mass energy uses the scenario's masses, lengths and g)"
        )
    if source == PINOCCHIO and mujoco_residual <= bound:
        return (
            "MuJoCo's own balance holds, so the simulated model's inertias or gravity are "
            "not the URDF's (Pinocchio's energy is the URDF's)"
        )
    return (
        "energy appears or vanishes that the book has no term for: a first-order "
        "integrator, passive or constraint forces, or motors that do not apply ctrl"
    )


def energy_balance(
    source: str, value: float, tol: Tolerance, *, detail: str, cause: str = ""
) -> Check:
    """Work of the joint torques against the change of energy by `source`."""
    ids = {POINT_MASS: CheckId.ENERGY_POINT_MASS, PINOCCHIO: CheckId.ENERGY_PINOCCHIO}
    return make_check(
        ids.get(source, CheckId.ENERGY_MUJOCO),
        value,
        tol,
        meaning=f"the work of the joint torques equals the change of kinetic plus potential "
        f"energy ({source}) over the run",
        detail=detail,
        cause=cause,
    )


def refined(
    coarse: EnergyBalance,
    fine: tuple[EnergyBalance, EnergyBalance] | list[EnergyBalance],
    *,
    dts: tuple[float, float, float],
    integrator: str,
    steps: int,
    energy_scale: float,
    float32: bool = False,
    reference: str = POINT_MASS,
) -> EnergyBalance:
    """`coarse` with both residuals refined by the balances `fine` at dt/2 and dt/4.

    Args:
        coarse, fine: The balances of the run and its two reruns, on the run's grid.
        dts: The three timesteps [s]. integrator: The runs' (its energy order).
        steps: The finest rerun's steps, whose round-off the floor counts.
        energy_scale: The energies' own size [J]; float64's floor is of the larger of it
            and max |W| (a 1 um move exchanges 6e-5 J of energies of 15 J).
        float32: MuJoCo Warp's states: float32's noise, not float64's.
        reference: What the second energy is (POINT_MASS or PINOCCHIO).
    """
    scale = float(np.abs(coarse.work).max())
    floor = (
        tolerances_float32.float32_state_floor(max(scale, energy_scale), steps)
        if float32
        else tolerances.roundoff_floor(max(scale, energy_scale), steps)
    )
    refinements = tuple(
        verification.refine(
            (getattr(coarse, name), *(getattr(f, name) for f in fine)),
            quantity=f"energy residual by {source}",
            unit="J",
            dts=dts,
            expected_order=verification.ENERGY_ORDER[integrator],
            floor=floor,
        )
        for name, source in (
            ("residual_mujoco", "MuJoCo's energy"),
            (
                "residual_point_mass",
                "the point-mass energy" if reference == POINT_MASS else reference,
            ),
        )
    )
    return dataclasses.replace(coarse, refinements=refinements)


class EnergyStage(Stage):
    """The work of the held torques against the change of energy, MuJoCo's and the book's."""

    field = "energy"

    def run(self, evidence: Evidence) -> EnergyBalance:
        def of(run: mujoco_sim.Rollout, ctrl: FloatArray, every: int) -> EnergyBalance:
            # A rerun's energies only at the run's step times (its every k-th state): the
            # refinement compares those; the work W sums all of its steps.
            qpos, qvel = run.qpos[::every], run.qvel[::every]
            return balance(
                run.t, run.qpos, run.qvel, ctrl, arm=evidence.scenario.arm,
                mujoco_energy=mujoco_model.energies(evidence.model, qpos, qvel), every=every,
            )  # fmt: skip

        coarse = of(evidence.rollout, evidence.plan.controls.ctrl, 1)
        (half, quarter) = evidence.reruns
        fine = (of(half.rollout, half.ctrl, 2), of(quarter.rollout, quarter.ctrl, 4))
        return refined(
            coarse, fine, dts=(evidence.plan.dt, half.dt, quarter.dt),
            integrator=evidence.scenario.integrator, steps=len(quarter.ctrl),
            energy_scale=_energy_scale(evidence), float32=evidence.float32,
        )  # fmt: skip

    def checks(self, result: EnergyBalance, evidence: Evidence) -> tuple[Check, ...]:
        return checks_of(result, float32=evidence.float32, energy_scale=_energy_scale(evidence))


def _energy_scale(evidence: Evidence) -> float:
    """The energies' magnitude along the plan, by the scenario's point masses [J]."""
    s, n = evidence.plan.states, evidence.plan.n_grid
    return conditioning.energy_scale(s.theta[:n], s.omega[:n], evidence.scenario.arm)
