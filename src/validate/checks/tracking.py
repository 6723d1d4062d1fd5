"""Tracking: the simulated end effector against the commanded point of the straight path."""

from __future__ import annotations

from validate.checks import tolerances
from validate.checks.check import Check, CheckId, Tolerance, make_check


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
