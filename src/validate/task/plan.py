"""The run's plan, built once: the step grid, the cross-check states, the held controls.

MuJoCo's integrators hold `ctrl` over a whole step. Holding the torque of the step's
midpoint t_k + dt/2 makes the held control a second-order approximation of tau(t) over
the step (the midpoint rule), so RK4 with these controls converges at second order;
holding the torque at the step's start would cost one order (first order, with any
integrator). The grid must contain the profile's switch time, so that no step straddles
the jump in acceleration.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from validate.arm import closed_form
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.errors import ValidateError
from validate.task.path import StraightLinePath
from validate.task.trajectory import JointTrajectory, sample


class Timed(Protocol):
    """What a step grid is judged by: the book's path, or a robot's line (`track`)."""

    @property
    def duration(self) -> float: ...

    @property
    def switch_times(self) -> tuple[float, ...]: ...


# dt "divides" a time T when T / dt is within GRID_RTOL * T / dt of an integer N. A dt and
# a T typed as decimals are each within half an ulp (1.1e-16 relative) of their values, and
# the division adds another half ulp, so the step count of a true divisor is off by at most
# a few 1e-16 relative (0.5 / 0.001 = 500.00000000000006, 1.2 / 0.00025 off by 2e-16):
# 1e-12 accepts those with four orders to spare, and refuses a dt off by more than 1e-12
# relative, whose steps would end that far from the switch or the end (dt = 0.001000000001
# misses the 1 s end by 1e-9 s).
GRID_RTOL = 1e-12
# The most steps of any grid a run builds, the finest being its rerun at dt/4: a run of
# 1e6 steps (4e6 at dt/4, 7e6 simulated in all) takes about 4 minutes and 1.7 GB on 2
# cores, and Example 3A's three runs at dt = 1e-6 s already differ by no more than
# round-off (solution verification: nothing is left to converge), so a smaller dt buys
# nothing but time and memory, and is more likely a typo (past 1e12 steps GRID_RTOL would
# let any dt "divide"). budget.refuse_too_fine holds the reruns to it, and
# budget.refuse_beyond_memory judges memory, both before a run starts.
MAX_STEPS = 4_000_000
# The solution verification reruns every run at dt/2 and dt/4: the finest rerun takes this
# many times the run's steps, and MAX_STEPS holds it (budget.refuse_too_fine).
FINEST_RERUN = 4


def check_timestep(path: Timed, dt: float) -> None:
    """Refuses a timestep that does not divide the duration and every switch time.

    "Divides" to GRID_RTOL relative: the steps of a dt within float64 round-off of a
    divisor land on the switch times and the end; any other dt is refused.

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
            # 15 digits: a dt off a divisor by 1e-12 relative must not print as the divisor.
            raise ValidateError(
                f"dt = {dt:.15g} s does not divide the {name} {when:.15g} s "
                f"({when / dt:.12g} steps, not a whole number to {GRID_RTOL:g} relative); "
                f"choose a dt that does, such as {suggest_dt(dt, [w for _, w in times]):g} s"
            )


def refusal(path: Timed, dt: float) -> str | None:
    """Why a run of `path` at `dt` would be refused, in a few words; None when it is not.

    The run's own grid (:func:`check_timestep`) and its finest rerun at dt/4, which
    budget.refuse_too_fine holds to MAX_STEPS: the one rule for a dt the harness accepts,
    so that advice never names a dt the run would refuse.
    """
    try:
        check_timestep(path, dt)
    except ValidateError:
        return f"dt = {dt:g} s does not divide the task's times or makes too many steps"
    steps = round(path.duration / dt)
    if FINEST_RERUN * steps > MAX_STEPS:
        return (
            f"its rerun at dt/{FINEST_RERUN} would make {FINEST_RERUN * steps:.3g} steps, more "
            f"than the {MAX_STEPS:.0e} the harness runs; the finest dt it runs is "
            f"{FINEST_RERUN * path.duration / MAX_STEPS:.3g} s"
        )
    return None


def step_grid(path: Timed, dt: float) -> FloatArray:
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


def shortest_piece(path: StraightLinePath) -> float:
    """The shortest smooth piece of the motion [s]: the least time between its start, its
    switch times and its end (0.5 s for Example 3A, the duration for a quintic)."""
    edges = (0.0, *path.switch_times, path.duration)
    return min(b - a for a, b in itertools.pairwise(edges))


def study_steps(
    path: StraightLinePath,
    dt: float,
    targets: Sequence[float],
    *,
    coarsest: float = math.inf,
) -> tuple[float, ...]:
    """Distinct timesteps [s] near `targets` that divide the duration and every switch time,
    none coarser than `coarsest` [s] (a target above it is taken as `coarsest`).

    `dt` divides them all (the step grid requires it), so in units of dt the times are
    integers N_i; every T_c / k with T_c = gcd(N_i) dt divides them too. Each target h
    becomes T_c / k with k = round(T_c / h), raised where needed to one more than the
    previous target's k, so targets that round alike still give distinct steps: the
    convergence study's 25, 20, 10, 5, 2.5 and 1 ms stay exact for Example 3A (T_c = 0.5 s);
    a short or oddly timed task gets steps close to them, or finer ones where T_c is coarse
    for the targets (T_c = 10 ms gives 10, 5, 3.33, 2.5, 2 and 1 ms).

    Args:
        path: The task.
        dt: A timestep [s] that divides every time of the task.
        targets: The timesteps wanted [s], largest first.
        coarsest: The largest step allowed [s] (the study's: a share of the task's
            shortest smooth piece, checks/study.py STEPS_PER_PIECE).

    Returns:
        One step per target [s], strictly decreasing.
    """
    counts = [round(t / dt) for t in (path.duration, *path.switch_times)]
    common = math.gcd(*counts) * dt
    chosen, k = [], 0
    for h in targets:
        # ceil, not round, where the cap binds: T_c / k must not exceed it.
        k = max(k + 1, round(common / h), math.ceil(common / coarsest * (1 - GRID_RTOL)))
        chosen.append(common / k)
    return tuple(chosen)


def dividing(path: StraightLinePath, dts: Sequence[float]) -> tuple[float, ...]:
    """The timesteps [s] of `dts` that divide the duration and every switch time."""
    return tuple(dt for dt in dts if _divides_all(path, dt))


def _divides_all(path: StraightLinePath, dt: float) -> bool:
    try:
        check_timestep(path, dt)
    except ValidateError:
        return False
    return True


def require_steps(
    path: StraightLinePath,
    dts: Sequence[float],
    *,
    coarse: int,
    points: int,
    finest: float,
    grid: Sequence[float],
    unit: float,
    per_piece: int | None = None,
    span: float = 1.0,
) -> tuple[tuple[float, ...], tuple[bool, ...]]:
    """The steps of `dts` [s] that divide the task's times, if enough remain for a study.

    A study of the observed order needs `points` dividing steps at least `finest`, and
    `points` among those after the first `coarse` of `dts` (see
    :func:`validate.checks.convergence.require_fit`).

    Args:
        path: The task. dts: The steps wanted [s], largest first.
        coarse: How many of the first `dts` are fitted for the highest order only.
        points: Least number of points of a fit.
        finest: Steps [s] finer than it do not count for the highest order.
        grid: The steps a suggested time grid must admit [s], each `unit` over a whole
            number.
        unit: The time [s] of which the steps are shares.
        per_piece: The least steps per smooth piece of the motion (`dts` already
            respect it), or None. span: The least ratio of the coarsest step it allows
            to `finest`: the highest order's fit must span it.

    Returns:
        (usable, coarse_steps): the dividing steps, and per step whether it is one of the
        first `coarse`.

    Raises:
        ValidateError: naming the steps the task allows and a grid of times that works.
    """
    piece = shortest_piece(path)
    if per_piece is not None and piece / per_piece < span * finest * (1 - GRID_RTOL):
        # Asymptotic steps (at most piece / per_piece) and steps above the floor (at least
        # `finest`) leave too narrow a window: a finer grid cannot help, a longer piece can.
        raise ValidateError(
            f"the convergence study needs its fourth-order steps between {finest * 1e3:g} ms "
            f"and 1/{per_piece} of the shortest smooth piece of the motion ({piece:g} s, "
            f"between the start, switch times and end), a span of at least {span:g}x, so "
            f"that its errors are asymptotic and above round-off; make every piece at least "
            f"{per_piece * span * finest:.4g} s long"
        )
    kept = [(dt, i < coarse) for i, dt in enumerate(dts) if _divides_all(path, dt)]
    usable = tuple(dt for dt, _ in kept)
    highest = [h for h in usable if h >= finest * (1 - GRID_RTOL)]
    lower = [h for h, c in kept if not c]
    if len(highest) >= points and len(lower) >= points:
        return usable, tuple(c for _, c in kept)
    times = ", ".join(f"{t:g} s" for t in path.switch_times)
    where = f"the duration {path.duration:g} s" + (f" and switch times {times}" if times else "")
    allowed = ", ".join(f"{h * 1e3:.4g}" for h in usable) or "none"
    # `grid` is shares 1/n_i of the unit (1/40 ... 1/1000 of it): multiples of
    # unit / gcd(n_i) admit it all (0.1 s for Example 3A's 1 s).
    suggested = unit / math.gcd(*(round(unit / h) for h in grid))
    raise ValidateError(
        f"the convergence study needs {points} timesteps of at least {finest * 1e3:g} ms "
        f"(and {points} finer than its {coarse} coarsest) that divide {where}, but the steps "
        f"it can take are {allowed} ms; make those times multiples of a coarser step, such "
        f"as {suggested:.4g} s"
    )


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


# What every run's controls are, as the results' settings say it.
HELD_CONTROLS = "analytic torque at each step's midpoint, held over the step"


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
