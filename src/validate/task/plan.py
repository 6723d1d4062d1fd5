"""The run's plan, built once: the step grid, the cross-check states, the held controls.

MuJoCo's integrators hold `ctrl` over a whole step. Holding the torque of the step's
midpoint t_k + dt/2 makes the held control a second-order approximation of tau(t) over
the step (the midpoint rule), so RK4 with these controls converges at second order;
holding the torque at the step's start would cost one order (first order, with any
integrator). The grid must contain the profile's switch time, so that no step straddles
the jump in acceleration.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from validate.arm import closed_form
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.errors import ValidateError
from validate.task.path import StraightLinePath
from validate.task.trajectory import JointTrajectory, sample

# dt "divides" a time T when T / dt is within this of an integer: generous for decimal
# inputs such as 0.5 / 0.001 (off by ~1e-13), tight against a real mismatch (>= 1e-3).
GRID_RTOL = 1e-9
# The most steps of any grid a run builds, the finest being its rerun at dt/4: a run of
# 1e6 steps (4e6 at dt/4, 7e6 simulated in all) takes about 4 minutes and 1.7 GB on 2
# cores, and Example 3A's three runs at dt = 1e-6 s already differ by no more than
# round-off (solution verification: nothing is left to converge), so a smaller dt buys
# nothing but time and memory, and is more likely a typo (past 1e9 steps GRID_RTOL would
# let any dt "divide"). pipeline.refuse_too_fine holds the reruns to it, and
# pipeline.refuse_beyond_memory judges memory, both before a run starts.
MAX_STEPS = 4_000_000


def check_timestep(path: StraightLinePath, dt: float) -> None:
    """Refuses a timestep that does not divide the duration and every switch time.

    The one place where a timestep is judged: a scenario's dt when the scenario is made,
    any other dt when a grid is built for it (:func:`step_grid`).

    Raises:
        ValidateError: naming the time dt does not divide and a dt that does, or when dt
            makes more than MAX_STEPS steps.
    """
    if path.duration / dt > MAX_STEPS:
        raise ValidateError(
            f"dt = {dt:g} s makes {path.duration / dt:.3g} steps over the {path.duration:g} s "
            f"move, more than the {MAX_STEPS:.0e} the harness runs; choose a larger dt"
        )
    times = [("duration", path.duration)] + [("switch time", ts) for ts in path.switch_times]
    for name, when in times:
        if not _divides(dt, when):
            raise ValidateError(
                f"dt = {dt:g} s does not divide the {name} {when:g} s ({when / dt:.6g} steps); "
                f"choose a dt that does, such as {suggest_dt(dt, [w for _, w in times]):g} s"
            )


def step_grid(path: StraightLinePath, dt: float) -> FloatArray:
    """Step times 0, dt, ..., T, containing every switch time exactly.

    Args:
        path: The task; its duration and switch times must be multiples of dt.
        dt: Timestep in [s].

    Returns:
        Times in [s], shape (N + 1,), with N = T / dt.

    Raises:
        ValidateError: when dt does not divide the duration and each switch time.
    """
    check_timestep(path, dt)
    n = round(path.duration / dt)
    # Integers times dt, not cumulative sums, so the switch time is hit exactly.
    t = np.arange(n + 1) * (path.duration / n)
    for ts in path.switch_times:
        t[round(ts / dt)] = ts
    return t


def _divides(dt: float, when: float) -> bool:
    steps = when / dt
    return abs(steps - round(steps)) <= GRID_RTOL * max(1.0, steps)


def suggest_dt(dt: float, times: Sequence[float]) -> float:
    """The largest of 1, 2, 5 x 10^k below dt that divides every time."""
    for exponent in range(math.floor(math.log10(dt)), -10, -1):
        for mantissa in (5, 2, 1):
            candidate = mantissa * 10.0**exponent
            if candidate <= dt and all(_divides(candidate, t) for t in times):
                return candidate
    return dt


@dataclass(frozen=True)
class ControlPlan:
    """Torques to hold over each step.

    Attributes:
        t_grid: Step times [s], shape (N + 1,).
        midpoints: The commanded motion at t_k + dt/2, length N.
        ctrl: Held torque per step [N*m], shape (N, 2), by (3.21) and (3.14).
    """

    t_grid: FloatArray
    midpoints: JointTrajectory
    ctrl: FloatArray


def midpoint_controls(path: StraightLinePath, arm: Arm, *, elbow: str, dt: float) -> ControlPlan:
    """Analytic torques sampled at each step's midpoint, one row per step."""
    return _held_at_midpoints(path, arm, elbow=elbow, t_grid=step_grid(path, dt))


def _held_at_midpoints(
    path: StraightLinePath, arm: Arm, *, elbow: str, t_grid: FloatArray
) -> ControlPlan:
    t_mid = 0.5 * (t_grid[:-1] + t_grid[1:])
    midpoints = sample(path, arm, elbow=elbow, t=t_mid)
    ctrl = closed_form.torques(midpoints.theta, midpoints.omega, midpoints.alpha, arm).total
    return ControlPlan(t_grid=t_grid, midpoints=midpoints, ctrl=ctrl)


def stage_torques(
    path: StraightLinePath, arm: Arm, *, elbow: str, t_grid: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The analytic torque at each step's start, midpoint and end, one-sided inside the step.

    Args:
        path: The commanded motion.
        arm: Parameters of (3.14)/(3.21).
        elbow: Inverse-kinematics branch.
        t_grid: Step times [s], shape (N + 1,).

    Returns:
        (start, midpoint, end) [N*m], each shape (N, 2): at t_k from the right, at
        t_k + dt/2, and at t_{k+1} from the left.
    """

    def tau(t: FloatArray, side: int) -> FloatArray:
        s = sample(path, arm, elbow=elbow, t=t, side=side)
        return closed_form.torques(s.theta, s.omega, s.alpha, arm).total

    return (
        tau(t_grid[:-1], +1),
        tau(0.5 * (t_grid[:-1] + t_grid[1:]), +1),
        tau(t_grid[1:], -1),
    )


@dataclass(frozen=True)
class Plan:
    """What one run computes before any engine runs, built once and handed down.

    Attributes:
        path: The task.
        arm: The parameters of the torques and the IK (the model's).
        elbow: Inverse-kinematics branch.
        dt: Timestep [s].
        t_grid: Step times [s], shape (N + 1,).
        states: The cross-check states: the commanded motion at every step time, then the
            left side of each switch time, length N + 1 + number of switches.
        controls: The analytic torque of each step's midpoint, held over the step.
    """

    path: StraightLinePath
    arm: Arm
    elbow: str
    dt: float
    t_grid: FloatArray
    states: JointTrajectory
    controls: ControlPlan

    @property
    def n_grid(self) -> int:
        """Number of step times N + 1: the first rows of `states` are on the grid."""
        return len(self.t_grid)


def build(path: StraightLinePath, arm: Arm, *, elbow: str, dt: float) -> Plan:
    """The plan of a run of `path` at timestep `dt`, with the torques of `arm`.

    The states are planned before the controls, so an infeasible path is refused at the
    first step time it fails.

    Raises:
        ValidateError: a timestep that does not divide the task's times, or a state the
            arm cannot reach.
    """
    t_grid = step_grid(path, dt)
    t_states = np.concatenate([t_grid, path.switch_times])
    sides = np.concatenate([np.ones_like(t_grid), -np.ones(len(path.switch_times))])
    states = sample(path, arm, elbow=elbow, t=t_states, side=sides)
    controls = _held_at_midpoints(path, arm, elbow=elbow, t_grid=t_grid)
    return Plan(path, arm, elbow, dt, t_grid, states, controls)
