"""Tracking: the simulated end effector against the commanded point of the straight path."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.task.scenario import Scenario


@dataclass(frozen=True)
class Tracking:
    """End-effector error of the simulation against the commanded path, in [m]."""

    max_error_m: float
    rms_error_m: float
    final_error_m: float
    max_cross_track_m: float
    max_along_track_m: float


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


def tracking(
    max_error: float,
    t_worst: float,
    integrator: str,
    dt: float,
    *,
    tol: Tolerance = tolerances.TRACKING,
) -> Check:
    """Max distance of the simulated end effector from the commanded point."""
    return make_check(
        CheckId.TRACKING,
        max_error,
        tol,
        meaning="MuJoCo, driven open loop by the analytic torques, keeps the end effector on "
        "the commanded point of the straight path",
        detail=f"{integrator} at dt = {dt:g} s; largest at t = {t_worst:.3f} s",
    )


def tracking_tolerance(scenario: Scenario) -> Tolerance:
    """Example 3A's bound, or 2 C dt^2 with the C the scenario declares it measured."""
    if scenario.tracking_error_constant is None:
        return tolerances.TRACKING
    return tolerances.tracking_tolerance(
        scenario.tracking_error_constant, scenario.dt, scenario=scenario.name
    )


class TrackingStage(Stage):
    """MuJoCo, driven open loop by the held controls, against the commanded path."""

    def run(self, evidence: Evidence) -> TrackingError:
        p = evidence.plan
        error = evidence.rollout.site - p.states.path.p[: p.n_grid]
        along = error @ p.path.direction
        cross = error @ p.path.normal
        norm = np.linalg.norm(error, axis=1)
        summary = Tracking(
            max_error_m=float(norm.max()),
            rms_error_m=float(np.sqrt(np.mean(norm**2))),
            final_error_m=float(norm[-1]),
            max_cross_track_m=float(np.abs(cross).max()),
            max_along_track_m=float(np.abs(along).max()),
        )
        t_worst = float(p.t_grid[int(np.argmax(norm))])
        return TrackingError(summary, along, cross, norm, t_worst)

    def checks(self, result: TrackingError, evidence: Evidence) -> tuple[Check, ...]:
        sc = evidence.scenario
        return (
            tracking(
                result.summary.max_error_m, result.t_worst, sc.integrator, sc.dt,
                tol=tracking_tolerance(sc),
            ),
        )  # fmt: skip
