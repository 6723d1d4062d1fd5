"""The convergence study on MuJoCo Warp: the held-control variants batched over worlds,
fitted above float32's round-off floor.

Warp's option `timestep` is per world and its integrator per model, so each integrator's
runs at every timestep of the study, and RK4's two control holdings, step together as the
worlds of one launch a step (:func:`validate.engines.mujoco_warp.simulate_refined`).

The variants whose torque changes within a step (each RK4 stage's own, by `mjcb_control`,
and the harness's reference RK4 over `mj_forward`) need a MuJoCo C callback or MuJoCo C's
forward dynamics: they cannot run on Warp, and are listed as not run (study.NOT_RUN_REASON),
so the continuous-time accuracy check is not made either.

Warp keeps its state in float32: a run of N steps carries about sqrt(N) u X of round-off
in positions of size X (:func:`validate.checks.tolerances_float32.float32_fit_floor`, the floor of
each run by its own steps). An error at or below its run's floor is float32's, not the
integrator's: it is left out of the fit, and the variant says from which timestep its
error stands at the floor (where it stops shrinking), instead of a wrong order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.checks import tolerances_float32
from validate.checks.study import (
    MIN_FIT_POINTS,
    NOT_RUN_REASON,
    VARIANTS,
    WARP_EXPLANATION,
    ConvergenceStudy,
    Variant,
    VariantResult,
    observed_order,
)
from validate.engines import mujoco_arm, mujoco_model, mujoco_warp
from validate.engines.runs import Divergence, Rollout
from validate.task import plan, trajectory
from validate.task.path import StraightLinePath

ON_WARP = tuple(v for v in VARIANTS if v.controls != "stages")


@dataclass(frozen=True)
class Worlds:
    """The study's Warp worlds of one integrator: one per (variant, timestep).

    Attributes:
        keys: Each world's variant key. dts: Each world's timestep [s].
        ctrls: Each world's held controls [N*m], shape (n_i, nu).
    """

    keys: tuple[str, ...]
    dts: tuple[float, ...]
    ctrls: tuple[FloatArray, ...]


def worlds(
    model: mujoco_model.Model,
    path: StraightLinePath,
    arm: Arm,
    *,
    elbow: str,
    dts: tuple[float, ...],
) -> dict[str, Worlds]:
    """The held-control variants' worlds at `dts` [s], by integrator: a launch each, or
    more worlds of a launch the run makes anyway (pipeline.gather: the run's own rk4)."""
    held: dict[str, list[FloatArray]] = {"start": [], "midpoint": []}
    for dt in dts:
        stages = plan.stage_torques(path, arm, elbow=elbow, t_grid=plan.step_grid(path, dt))
        held["start"].append(mujoco_arm.controls(model, stages[0]))
        held["midpoint"].append(mujoco_arm.controls(model, stages[1]))
    found = {}
    for integrator in dict.fromkeys(v.integrator for v in ON_WARP):
        variants = [v for v in ON_WARP if v.integrator == integrator]
        found[integrator] = Worlds(
            keys=tuple(v.key for v in variants for _ in dts),
            dts=tuple(dt for _ in variants for dt in dts),
            ctrls=tuple(c for v in variants for c in held[v.controls]),
        )
    return found


def run(
    model: mujoco_model.Model,
    path: StraightLinePath,
    arm: Arm,
    *,
    elbow: str,
    dts: tuple[float, ...],
    coarse_steps: tuple[bool, ...],
    scale: float,
    unit: float,
    ran: Mapping[str, Sequence[Rollout]] | None = None,
) -> ConvergenceStudy:
    """Runs the held-control variants on Warp, one batched launch per integrator.

    Args:
        model: The compiled arm.
        path: The commanded motion. arm: Parameters of the torques. elbow: IK branch.
        dts: The usable timesteps [s], largest first (convergence.require_fit's).
        coarse_steps: Per timestep, whether it enters the fourth-order fits only.
        scale: The path's largest coordinate [m] (of float32's floor).
        unit: The task's time unit [s].
        ran: The rollouts of an integrator's :func:`worlds` already run (in the run's
            own launch), by integrator; the others are run here.
    """
    start = trajectory.sample(path, arm, elbow=elbow, t=[0.0])
    q0, qd0 = start.theta[0], start.omega[0]
    p_cmd = {dt: path.sample(plan.step_grid(path, dt)).p for dt in dts}
    errors: dict[str, list[float]] = {v.key: [] for v in ON_WARP}
    diverged: dict[str, list[Divergence | None]] = {v.key: [] for v in ON_WARP}
    for integrator, w in worlds(model, path, arm, elbow=elbow, dts=dts).items():
        runs = (ran or {}).get(integrator) or mujoco_warp.simulate_refined(
            model, q0, qd0, w.ctrls, dts=w.dts, integrator=integrator
        )
        for key, dt, r in zip(w.keys, w.dts, runs, strict=True):
            errors[key].append(float(np.linalg.norm(r.site - p_cmd[dt], axis=1).max()))
            diverged[key].append(r.divergence)
    floors = tuple(
        tolerances_float32.float32_fit_floor(scale, round(path.duration / dt)) for dt in dts
    )
    results = tuple(
        fit(v, tuple(errors[v.key]), dts, floors, coarse_steps, tuple(diverged[v.key]))
        for v in ON_WARP
    )
    return ConvergenceStudy(
        dts=tuple(dts),
        results=results,
        roundoff_floor_m=max(floors),
        unit_s=unit,
        engine="warp",
        fit_floors_m=floors,
        not_run=tuple((v.key, v.label) for v in VARIANTS if v.controls == "stages"),
        not_run_reason=NOT_RUN_REASON,
        explanation=WARP_EXPLANATION,
    )


def fit(
    variant: Variant,
    errors: tuple[float, ...],
    dts: tuple[float, ...],
    floors: tuple[float, ...],
    coarse_steps: tuple[bool, ...],
    divergences: tuple[Divergence | None, ...] = (),
) -> VariantResult:
    """One variant's order, fitted over the errors above their runs' float32 floors.

    The coarse steps enter a lower order's fit as in MuJoCo C's study only when the floor
    leaves it fewer than MIN_FIT_POINTS finer ones (RK4 with midpoint-held torques on
    Example 3A: from 5 ms down its error is within a few floors of float32's): a fit over
    the coarse steps, which may bend a first-order slope past the asymptotic range, is
    still a fit that can fail, where too few points could only fail as NaN.

    Args:
        variant: What was run. errors: Its max error [m] per timestep.
        dts: The timesteps [s]. floors: Each run's float32 floor [m].
        coarse_steps: Per timestep, whether it is one of the study's coarse ones.
        divergences: Per timestep, where its run diverged, or None.
    """
    e = np.asarray(errors, dtype=float)
    above = tuple(bool(x) for x in np.isfinite(e) & (e > np.asarray(floors)))
    fourth = variant.expected_order >= 4
    finer = tuple(a and (fourth or not c) for a, c in zip(above, coarse_steps, strict=True))
    use = finer if sum(finer) >= MIN_FIT_POINTS else above
    # The floors are applied through `use`; observed_order's own floor is then none.
    order, fitted, residual = observed_order(dts, errors, floor=0.0, use=use)
    # A diverged run's error (non-finite) is not at float32's floor: the stability check's.
    at_floor = tuple(bool(x) for x in np.isfinite(e) & (e <= np.asarray(floors)))
    return VariantResult(
        variant, errors, order, fitted, residual, (), divergences, floor_from_dt=floor_from(
            dts, at_floor
        ),
    )  # fmt: skip


def floor_from(dts: tuple[float, ...], at_floor: tuple[bool, ...]) -> float | None:
    """The largest timestep [s] from which every finer run's error is at its float32 floor
    (finite and at most the floor): where the error stops shrinking with dt; None when the
    finest stands above it or diverged (a non-finite error is no floor: the run is the
    stability check's)."""
    found = None
    for dt, a in reversed(tuple(zip(dts, at_floor, strict=True))):
        if not a:
            break
        found = dt
    return found


def floor_note(study: ConvergenceStudy, r: VariantResult) -> str:
    """For an order check's detail: from which timestep the variant's error is at
    float32's floor, and how large it is there (where it stops shrinking)."""
    assert r.floor_from_dt is not None
    k = study.dts.index(r.floor_from_dt)
    at = r.errors[k:]  # finite: floor_from counts no diverged run
    return (
        f"; from dt = {r.floor_from_dt * 1e3:g} ms down its error is at float32's floor "
        f"({min(at):.2g} to {max(at):.2g} m, within "
        f"{tolerances_float32.FLOAT32_FIT_MARGIN:g} sqrt(N) "
        f"u X = {study.fit_floors_m[k]:.2g} to {study.fit_floors_m[-1]:.2g} m of each run's "
        "float32 round-off), so those runs are left out of the fit: refining dt cannot tell "
        "float32's round-off from an error of that size (python -m validate engines "
        "compares Warp with MuJoCo C at the same dt)"
    )
