"""What the task does to an error, and the limits MuJoCo sets, judged before the run.

Open loop nothing pulls the arm back to its path: a perturbation of the state (one step's
round-off) grows as the task lets it, by at most G = exp(sqrt(g / (l1 + l2)) T) over a
move of duration T (an inverted pendulum of the arm's reach; the factor MuJoCo Warp's
state bound uses, :func:`validate.checks.tolerances_float32.open_loop_growth`). So the
round-off floor of the run's positions is G times float64's 10 N eps X
(:func:`validate.checks.tolerances.open_loop_floor`), and a position bound below it
(the tracking tolerance, the convergence study's continuous-time bound) is one no float64
run can be held to: it is refused before the run, as are torques MuJoCo cannot take
(above mjMAXVAL) and point masses MuJoCo cannot make fine enough (mjMINVAL). Every number
here comes from the scenario alone (its arm, path, dt), before any engine runs.
"""

from __future__ import annotations

import math

import numpy as np

from validate.arm import kinematics
from validate.arm.energy import point_mass_energy
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Tolerance
from validate.checks.tolerances_float32 import open_loop_growth
from validate.errors import ValidateError
from validate.task import modelgen, plan
from validate.task.scenario import Scenario

# MuJoCo's mjMAXVAL [its units: N*m for a control]: mj_step zeroes a control larger in
# magnitude (mjWARN_BADCTRL) and resets a state or acceleration beyond it, so a task whose
# torques exceed it cannot be run at all; judged on the plan's closed-form torques.
MJMAXVAL = 1e10
# MuJoCo's mjMINVAL [kg*m^2]: the smallest inertia its compiler accepts on a moving body.
MJMINVAL = modelgen.MJMINVAL


def growth(scenario: Scenario) -> float:
    """How much the open-loop task may grow a perturbation over the move (dimensionless)."""
    arm = scenario.arm
    return open_loop_growth(scenario.duration, arm.l1 + arm.l2, arm.g)


def position_scale(scenario: Scenario) -> float:
    """X [m] of the position floor: the largest of the path's coordinates and the arm's
    reach (the end effector's position is computed from angles on links that long)."""
    return max(scenario.path.position_scale, scenario.arm.l1 + scenario.arm.l2)


def position_floor(scenario: Scenario, dt: float, *, factor: int = 1) -> Tolerance:
    """The grown round-off floor [m] of a run of `scenario` at `dt` (`factor` times its
    steps: plan.FINEST_RERUN for the finest rerun of its solution verification)."""
    steps = factor * round(scenario.duration / dt)
    return tolerances.open_loop_floor(position_scale(scenario), steps, growth(scenario))


def _grows(scenario: Scenario) -> str:
    return _grows_over(growth(scenario), scenario.duration)


def _grows_over(growth: float, duration: float) -> str:
    return f"open-loop error grows x e^{math.log(growth):.3g} over {duration:g} s"


def refuse_unmeetable(scenario: Scenario) -> None:
    """Refuses a position bound no float64 run can meet: the tracking tolerance at the
    run's dt, and the convergence study's continuous-time bound at its step.

    Raises:
        ValidateError: naming the growth, the floor and the bound.
    """
    tol = tolerances.tracking_tolerance(scenario.tracking_tolerance, scenario.length)
    floor = position_floor(scenario, scenario.dt)
    if tol.value < floor.value:
        scale, steps = position_scale(scenario), round(scenario.duration / scenario.dt)
        one_step = tolerances.open_loop_floor(scale, 1, growth(scenario))
        dts = (
            "no dt helps (one step's round-off already grows past it)"
            if tol.value < one_step.value
            else "a smaller dt only adds steps"
        )
        # The growth is the cause when float64's floor alone would be within the tolerance.
        grown = tolerances.roundoff_floor(scale, steps) <= tol.value
        raise ValidateError(
            f"{_grows(scenario) + ': ' if grown else ''}float64's round-off of positions up "
            f"to {scale:.4g} m over {steps} steps, grown x{growth(scenario):.3g} open loop, "
            f"reaches {floor.value:.3g} m, above the tracking tolerance {tol.value:.3g} m, "
            f"and {dts}; {'shorten the move or ' if grown else ''}loosen the tolerance "
            f"([checks] tracking_tolerance >= {floor.value:.2g})"
        )
    # Here, not at the top: the results (which load without MuJoCo) import the tracking
    # checks, which import this module; the study's modules import the engines.
    from validate.checks import convergence
    from validate.checks.study import ACCURACY_FRACTION

    unit = convergence.time_unit(scenario.path, scenario.arm)
    study_dt = unit * ACCURACY_FRACTION
    steps = round(scenario.duration / study_dt)
    bound = tolerances.continuous_time_tolerance(
        scenario.length, scenario.path.position_scale, steps
    )
    floor = tolerances.open_loop_floor(position_scale(scenario), steps, growth(scenario))
    if bound.value < floor.value:
        # The growth is the cause when float64's floor alone would be within the bound;
        # else the path is too short against its coordinates for the study to see orders.
        scale = position_scale(scenario)
        grown = tolerances.roundoff_floor(scale, steps) <= bound.value
        needed = (floor.value - bound.value) / tolerances.CONTINUOUS_TIME_PER_METRE
        fix = "shorten the move" if grown else f"lengthen the path (>= {needed:.2g} m)"
        raise ValidateError(
            f"{_grows(scenario) + ': ' if grown else ''}float64's round-off of positions up "
            f"to {scale:.4g} m over the convergence study's {steps} steps at dt = "
            f"{study_dt:g} s, grown x{growth(scenario):.3g} open loop, reaches "
            f"{floor.value:.3g} m, above its continuous-time bound {bound.value:.3g} m for "
            f"a {scenario.length:.3g} m path; {fix}"
        )


def refuse_torques(ctrls: list[FloatArray] | tuple[FloatArray, ...], t: FloatArray) -> None:
    """Refuses torques MuJoCo cannot apply: larger than mjMAXVAL in magnitude.

    Args:
        ctrls: The held torques of the run (and its reruns) [N*m], each shape (n, 2).
        t: The step times of the first, for the message [s].

    Raises:
        ValidateError: with the peak torque, the joint and when.
    """
    peaks = [float(np.abs(c).max()) for c in ctrls]
    if max(peaks) <= MJMAXVAL:
        return
    first = np.abs(ctrls[0])
    k, joint = np.unravel_index(int(np.argmax(first)), first.shape)
    raise ValidateError(
        f"the task's peak torque {max(peaks):.3g} N*m (tau{joint + 1} near t = "
        f"{float(t[k]):.3f} s, by (3.14)/(3.21)) is above MuJoCo's mjMAXVAL = {MJMAXVAL:g}, "
        "beyond which MuJoCo zeroes the controls and resets the run; use smaller masses, "
        "shorter links or a slower move"
    )


def refuse_pseudo_inertia(arm: Arm) -> None:
    """Refuses an arm whose generated point masses MuJoCo's mjMINVAL makes too wide: the
    pseudo-inertia the generator must write (no less than mjMINVAL) is above the point-mass
    limit PSEUDO_INERTIA_MAX m l^2 of the audit.

    Raises:
        ValidateError: naming the mass, m l^2 and both inertias.
    """
    length = min(arm.l1, arm.l2)
    for name, mass in (("m1", arm.m1), ("m2", arm.m2)):
        limit = tolerances.PSEUDO_INERTIA_MAX * mass * length**2
        written = modelgen.pseudo_inertia(mass, length)
        if written > limit:
            raise ValidateError(
                f"{name} = {mass:g} kg on a shorter link of {length:g} m has m l^2 = "
                f"{mass * length**2:.3g} kg*m^2: MuJoCo's smallest inertia mjMINVAL = "
                f"{MJMINVAL:g} kg*m^2 is above the point-mass limit "
                f"{tolerances.PSEUDO_INERTIA_MAX:g} m l^2 = {limit:.3g} kg*m^2, so no generated "
                "model is the book's point-mass arm; use larger masses or longer links, or "
                "pass your own --model"
            )


def refuse_engine_limits(scenario: Scenario, *, generated: bool) -> None:
    """The limits MuJoCo sets, known before the run: torques beyond mjMAXVAL (the plan's
    closed-form torques on the scenario's arm) and, for a generated model, point masses
    mjMINVAL makes too wide.

    Raises:
        ValidateError: one line, what is wrong and what to do.
    """
    p = plan.build(scenario.path, scenario.arm, elbow=scenario.elbow, dt=scenario.dt)
    refuse_torques([p.controls.ctrl], p.t_grid)
    if generated:
        refuse_pseudo_inertia(scenario.arm)


def refuse(scenario: Scenario, *, generated: bool) -> None:
    """Every limit of a run known before it: MuJoCo's (:func:`refuse_engine_limits`) and
    position bounds the open loop makes unmeetable (:func:`refuse_unmeetable`).

    Raises:
        ValidateError: one line, what is wrong and what to do.
    """
    refuse_engine_limits(scenario, generated=generated)
    refuse_unmeetable(scenario)


def dt_advice(scenario: Scenario, needed: float, tol: float) -> tuple[str, str]:
    """:func:`dt_advice_for` the book's arm on `scenario`'s path."""
    return dt_advice_for(
        scenario.path, scenario.integrator, needed, tol,
        scale=position_scale(scenario), growth=growth(scenario),
    )  # fmt: skip


def dt_advice_for(
    task: plan.Timed,
    integrator: str,
    needed: float,
    tol: float,
    *,
    scale: float,
    growth: float,
    unit: str = "m",
) -> tuple[str, str]:
    """What the tracking detail advises when a dt <= `needed` [s] would meet `tol` [m]:
    the dt to use, or, where the harness would refuse it or its grown round-off floor is
    above `tol`, that no accepted dt meets the tolerance with this integrator; with the
    options to rerun with ("--dt X", "--integrator rk4", or "" when none would do).

    Args:
        task: The run's duration and switch times (the book's path, or a robot's line).
        integrator: The run's. scale: X of the position floor [m] (the path's coordinates
            and the arm's reach). growth: The task's open-loop growth over its duration.
    """
    times = [task.duration, *task.switch_times]
    advised = plan.suggest_dt(needed, times)
    said = f"; by the observed order, dt <= {needed:.3g} s meets {tol:.3g} {unit}"
    refused = plan.refusal(task, advised)
    if refused is None:
        floor = tolerances.open_loop_floor(scale, round(task.duration / advised), growth).value
        if floor <= tol:
            return f"{said}: use --dt {advised:g}", f"--dt {advised:g}"
        grows = _grows_over(growth, task.duration)
        refused = f"at dt = {advised:g} s float64's round-off, {grows}, reaches {floor:.3g} {unit}"
    rerun = "--integrator rk4" if integrator != "rk4" else ""
    other = f"use {rerun}" if rerun else "shorten the move or loosen the tolerance"
    return (
        f"{said}, but {refused}: no accepted dt meets the tolerance with {integrator}; {other}"
    ), rerun


def energy_scale(theta: FloatArray, omega: FloatArray, arm: Arm) -> float:
    """The energies' own magnitude along the planned motion [J]: the largest kinetic energy
    plus |m1 g y1| + |m2 g y2| (potential measured from joint 1, as MuJoCo's is), the size
    of the terms E(t) - E(0) is a difference of, whose round-off the energy balance carries
    whatever work is exchanged."""
    kinetic = point_mass_energy(theta, omega, arm)[:, 0]
    elbow, tip = kinematics.forward(theta, arm)
    potential = arm.g * (arm.m1 * np.abs(elbow[:, 1]) + arm.m2 * np.abs(tip[:, 1]))
    return float(np.max(kinetic + potential))
