"""Tracking: the simulated end effector against the commanded point of the straight path."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from validate.arrays import FloatArray
from validate.checks import conditioning, precision, tolerances, verification
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.verification import Refinement
from validate.task import plan
from validate.task.scenario import Scenario


@dataclass(frozen=True)
class Tracking:
    """End-effector error of the simulation against the commanded path, in [m].

    `refinement` is the same error at dt/2 and dt/4, with its observed order and its
    extrapolation to dt -> 0 (solution verification).
    """

    max_error_m: float
    rms_error_m: float
    final_error_m: float
    max_cross_track_m: float
    max_along_track_m: float
    refinement: Refinement


@dataclass(frozen=True)
class TrackingError:
    """The error on the step grid; arrays of shape (N + 1,) in [m].

    Attributes:
        summary: Its maximum, rms, final value and largest components.
        along: Signed error along the path.
        cross: Signed error across the path (direction turned +90 deg).
        norm: Distance of the simulated end effector from the commanded point.
        t_worst: When the distance is largest [s].
    """

    summary: Tracking
    along: FloatArray
    cross: FloatArray
    norm: FloatArray
    t_worst: float


# Independent float32 roundings grow like a random walk, by sqrt(2) when the steps double
# (dt halved); an error of the physics stays the same, a truncation error shrinks.
ROUNDOFF_GROWTH = math.sqrt(2.0)
# What a failing tracking row says when its error stays as dt -> 0 (no dt is advised).
NOT_VANISHING = (
    "; no smaller dt meets the tolerance: the error does not vanish as dt -> 0 "
    "(see the solution verification)"
)
# Told apart from float32 by MuJoCo C at the same dt, which refining dt cannot do.
ENGINES_HINT = "python -m validate engines compares Warp with MuJoCo C at the same dt"


def float32_ceiling(r: Refinement, scenario: Scenario) -> float:
    """The largest end-effector error [m] the harness attributes to float32's round-off:
    the verification's float32 floor, 10 sqrt(N) 2^-24 X (N the finest rerun's steps, X
    the path's largest coordinate; :func:`validate.checks.precision.verification_floor`).
    Fixed by the task alone; within it refining dt cannot tell float32 from a physics
    error, above it the error is not called float32's.
    """
    path = scenario.path
    return precision.verification_floor(path.position_scale, round(path.duration / r.dts[-1]))


def float32_floor(r: Refinement, scenario: Scenario) -> float | None:
    """The error [m] a float32 engine stops at on the scenario's task, when the reruns
    show it; else None (:func:`validate.checks.precision.float32_floor`)."""
    path = scenario.path
    steps = round(path.duration / r.dts[-1])
    return precision.float32_floor(r, scale=path.position_scale, steps=steps)


def float32_floor_advice(r: Refinement, floor: float, tol: Tolerance) -> str:
    """What a failing tracking row says when a float32 engine's reruns stopped at `floor`
    above the tolerance: no dt meets it, and which dt buys nothing."""
    # Where the second-order truncation error alone would be the floor: a smaller dt buys
    # nothing. From the coarsest run, by the integrator's order.
    useful = min(r.dts[0] * (floor / r.errors[0]) ** (1.0 / r.expected_order), r.dts[0])
    u = tol.unit
    return (
        f"; below what float32 reaches on this task: about {floor:.2g} {u} (the error "
        f"is {r.errors[0]:.3g}, {r.errors[1]:.3g}, {r.errors[2]:.3g} {u} at dt = "
        f"{r.dts[0]:g}, {r.dts[1]:g}, {r.dts[2]:g} s: it no longer shrinks with dt; "
        f"within the size float32's round-off leaves), so no dt meets "
        f"{tol.value:.3g} {u} on Warp and one below {useful:.2g} s buys nothing: use a "
        f"looser tolerance (>= {floor:.2g} {u}) or --engine mujoco (float64); refining "
        f"dt cannot tell a physics error of that size from it ({ENGINES_HINT})"
    )


def float32_floor_note(r: Refinement, floor: float) -> str:
    """What the order and vanishing rows add when the finer reruns reached float32's
    floor and the runs were judged against the verification's float32 floor."""
    return (
        f"; the finer runs are at float32's floor on this task (about {floor:.2g} m): "
        "below it the error no longer shrinks with dt, whatever the physics, so the "
        f"runs are judged against 10 sqrt(N) u X = {r.floor:.3g} m, the floor within "
        "which no order is observable; an error of the physics within it would pass "
        f"unseen ({ENGINES_HINT})"
    )


def judged(
    error: float,
    t_worst: float,
    r: Refinement,
    tol: Tolerance,
    *,
    vanishing: bool,
    floor: float | None,
    integrator: str,
    dt: float,
    advise: Callable[[float], tuple[str, str]],
    engine: str = "MuJoCo Warp",
    said: str = "",
) -> dict[str, str]:
    """A tracking row's detail, cause and rerun, the book's arm's and a robot's alike:
    where the error peaks, and if it fails, why and what to rerun: float32's floor (no dt
    meets the tolerance on that engine), an error that does not vanish as dt -> 0 (no dt
    cures it), or the integrator's error and the dt that meets it.

    Args:
        error: The row's value, in `tol`'s unit. t_worst: When it is largest [s].
        r: Its solution verification. vanishing: Whether it vanishes as dt -> 0.
        floor: Where a float32 engine's reruns stopped shrinking (None: they did not).
        integrator, dt: The run's. engine: The float32 engine, for the cause.
        advise: The advice and rerun options for a dt that meets `tol`, given the dt
            the observed order asks (:func:`validate.checks.conditioning.dt_advice_for`).
        said: What the detail adds of the engine's precision ("" on float64).
    """
    detail = f"{integrator} at dt = {dt:g} s; largest at t = {t_worst:.3f} s{said}"
    cause = rerun = ""
    if not error <= tol.value:
        if floor is not None and floor > tol.value:
            detail += float32_floor_advice(r, floor, tol)
            cause = f"{engine}'s float32 round-off: its error stops at about {floor:.2g} {tol.unit}"
        elif not vanishing:
            detail += NOT_VANISHING
        elif math.isfinite(r.errors[0]):
            # Only a dt the harness accepts, and at which the task's grown round-off is
            # within the tolerance, is advised; else the detail says none meets it.
            advice, rerun = advise(r.dt_for(tol.value))
            detail += advice
            cause = (
                f"the integrator: {integrator}'s error at dt = {dt:g} s, which shrinks with dt"
                + ("" if rerun.startswith("--dt") else ", but no accepted dt meets the tolerance")
            )
    return {"detail": detail, "cause": cause, "rerun": rerun}


def tracking(
    result: TrackingError,
    scenario: Scenario,
    *,
    tol: Tolerance,
    vanishes: bool,
    float32: bool = False,
) -> Check:
    """Max distance of the simulated end effector from the commanded point.

    Args:
        result: The error of the run, and its refinement at dt/2 and dt/4.
        scenario: What was run (the detail names its integrator and dt).
        tol: What the user accepts.
        vanishes: Whether the error vanishes as dt -> 0 (else no dt can meet `tol`).
        float32: Whether the engine is float32 (MuJoCo Warp): an error that stops
            shrinking with dt is then its precision's floor, and the detail says so.
    """
    r = result.summary.refinement
    row = judged(
        result.summary.max_error_m,
        result.t_worst,
        r,
        tol,
        vanishing=vanishes,
        floor=float32_floor(r, scenario) if float32 else None,
        integrator=scenario.integrator,
        dt=scenario.dt,
        advise=lambda needed: conditioning.dt_advice(scenario, needed, tol.value),
    )
    return make_check(
        CheckId.TRACKING,
        result.summary.max_error_m,
        tol,
        meaning="MuJoCo, driven open loop by the analytic torques, keeps the end effector on "
        "the commanded point of the straight path",
        **row,
    )


class TrackingStage(Stage):
    """MuJoCo, driven open loop by the held controls, against the commanded path."""

    def run(self, evidence: Evidence) -> TrackingError:
        p = evidence.plan
        error = evidence.rollout.site - p.states.path.p[: p.n_grid]
        along = error @ p.path.direction
        cross = error @ p.path.normal
        norm = np.linalg.norm(error, axis=1)
        t_worst = float(p.t_grid[int(np.argmax(norm))])
        # Each rerun's steps k * j land on the run's step j: compare on the run's grid.
        fine = [r.rollout.site[:: round(p.dt / r.dt)] - p.states.path.p[: p.n_grid]
                for r in evidence.reruns]  # fmt: skip
        scale = float(np.abs(p.states.path.p).max())
        steps = len(evidence.reruns[1].ctrl)
        # Below this the runs differ by round-off: float64's, or float32's on MuJoCo Warp.
        floor = precision.state_floor(evidence, scale, steps)

        # On float64 the runs are judged against the floor the open-loop task grows
        # round-off to (Warp's float32 floors are their own).
        amplified = (
            None
            if evidence.float32
            else conditioning.position_floor(
                evidence.scenario, p.dt, factor=plan.FINEST_RERUN
            ).value
        )

        def refine(floor: float) -> Refinement:
            return verification.refine(
                (error, fine[0], fine[1]),
                quantity="end-effector error",
                unit="m",
                dts=(p.dt, evidence.reruns[0].dt, evidence.reruns[1].dt),
                expected_order=verification.TRACKING_ORDER[evidence.scenario.integrator],
                floor=floor,
                amplified_floor=amplified,
            )

        refinement = refine(floor)
        if evidence.float32 and float32_floor(refinement, evidence.scenario) is not None:
            # The reruns reached float32's floor: their differences are judged against the
            # floor of a verification (10 floors), within which no order is observable.
            refinement = refine(precision.verification_floor(scale, steps))
        summary = Tracking(
            max_error_m=float(norm.max()),
            rms_error_m=float(np.sqrt(np.mean(norm**2))),
            final_error_m=float(norm[-1]),
            max_cross_track_m=float(np.abs(cross).max()),
            max_along_track_m=float(np.abs(along).max()),
            refinement=refinement,
        )
        return TrackingError(summary, along, cross, norm, t_worst)

    def checks(self, result: TrackingError, evidence: Evidence) -> tuple[Check, ...]:
        sc = evidence.scenario
        r = result.summary.refinement
        vanishes = verification.vanishes_check(CheckId.TRACKING_VANISHES, r)
        order = verification.order_check(CheckId.TRACKING_ORDER, r)
        if evidence.float32 and r.errors[2] > ROUNDOFF_GROWTH * r.errors[1]:
            # Grown from dt/2 to dt/4 as float32's round-off does over twice the steps
            # (an error of the physics stays, a truncation error shrinks): too noisy to
            # blame the physics, so verification's claim that it is is taken back.
            claim = (
                f": the {r.quantity} does not vanish as dt -> 0, so it is not the "
                "integrator's; the model's physics differs from the book's"
            )
            vanishes = dataclasses.replace(
                vanishes,
                detail=vanishes.detail.replace(claim, "")
                + f"; it grows from {r.errors[1]:.3g} to {r.errors[2]:.3g} m from dt/2 to "
                "dt/4, as float32's round-off does over twice the steps: too noisy to "
                f"attribute to the physics ({ENGINES_HINT})",
            )
        floor = float32_floor(r, sc) if evidence.float32 else None
        if floor is not None:
            # The finest reruns reached float32's floor, and the runs were judged against
            # the verification's float32 floor (TrackingStage.run): the detail says so.
            note = float32_floor_note(r, floor)
            order = dataclasses.replace(order, detail=order.detail + note)
            vanishes = dataclasses.replace(vanishes, detail=vanishes.detail + note)
        return (
            tracking(
                result,
                sc,
                tol=tracking_tolerance(sc),
                vanishes=vanishes.passed,
                float32=evidence.float32,
            ),
            order,
            vanishes,
        )


def tracking_tolerance(scenario: Scenario) -> Tolerance:
    """What the scenario accepts: its [checks] tracking_tolerance, or 1e-6 m per metre."""
    return tolerances.tracking_tolerance(scenario.tracking_tolerance, scenario.length)
