"""The whole chain for one scenario: model -> torques three ways -> simulation -> checks.

The arm's parameters come from the compiled model (the one source of them); the
scenario's declared parameters are what the model audit holds the model to.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from validate import provenance
from validate.arm import closed_form, kinematics
from validate.arm.params import Arm
from validate.arrays import FloatArray
from validate.checks import audit as audit_checks
from validate.checks import convergence, energy, equations, terms, tolerances
from validate.checks import torques as torque_checks
from validate.checks import tracking as tracking_checks
from validate.checks import warnings as warning_checks
from validate.checks.check import Check, Tolerance
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim, pinocchio_model
from validate.engines.mujoco_arm import ArmFacts
from validate.errors import ValidateError
from validate.results import Results, Series, Settings, StudyResults, TableRow, Tracking
from validate.task import feasibility, plan, trajectory
from validate.task.path import StraightLinePath
from validate.task.scenario import Scenario

# The book's table (which the source breaks off before printing) at these times [s].
TABLE_TIMES = tuple(round(0.1 * k, 1) for k in range(11))


def run(scenario: Scenario, *, model_path: Path) -> Results:
    """Runs every check of the scenario on the model.

    Args:
        scenario: What to check and how to simulate it.
        model_path: The MJCF file of the arm.

    Raises:
        ValidateError: bad model file, or a task the arm cannot follow.
    """
    feasible = feasibility.check(scenario)
    model = mujoco_arm.load(model_path)
    facts = mujoco_arm.facts(model)
    arm = facts.arm
    path = scenario.path
    t_grid = plan.step_grid(path, scenario.dt)

    # The states of the cross-check: every step time, plus the left side of each switch.
    # Planned first, so an infeasible path is refused at the first step time it fails.
    t_states = np.concatenate([t_grid, path.switch_times])
    sides = np.concatenate([np.ones_like(t_grid), -np.ones(len(path.switch_times))])
    audit = audit_checks.audit_parameters(arm, scenario.arm)
    try:
        states = trajectory.sample(path, arm, elbow=scenario.elbow, t=t_states, side=sides)
    except ValidateError as exc:
        if audit.passed:
            raise
        # The task fits the scenario's arm (feasibility.check said so) but not the model's.
        raise ValidateError(
            f"the model's arm cannot follow the task because it is not the scenario's "
            f"({audit.detail}): {exc}"
        ) from None
    controls = plan.midpoint_controls(path, arm, elbow=scenario.elbow, dt=scenario.dt)
    parts = closed_form.torques(states.theta, states.omega, states.alpha, arm)
    tau_analytic = parts.total
    inverse = mujoco_model.inverse(model, states.theta, states.omega, states.alpha)
    tau_mujoco, inverse_warnings = inverse.tau, inverse.warnings
    pin_model = pinocchio_model.load_arm(model_path, gravity=np.array(facts.gravity))
    tau_rnea = pinocchio_model.rnea(pin_model, states.theta, states.omega, states.alpha)

    run_ = mujoco_sim.simulate(
        model,
        states.theta[0],
        states.omega[0],
        controls.ctrl,
        dt=scenario.dt,
        integrator=scenario.integrator,
    )
    n = len(t_grid)
    p_cmd = states.path.p[:n]
    error = run_.site - p_cmd
    along = error @ path.direction
    cross = error @ path.normal
    norm = np.linalg.norm(error, axis=1)
    worst = int(np.argmax(norm))

    check_list: tuple[Check, ...] = (
        audit,
        audit_checks.audit_assumptions(facts),
        torque_checks.torque_agreement("RNEA", tau_analytic, tau_rnea, t_states),
        torque_checks.torque_agreement("mj_inverse", tau_analytic, tau_mujoco, t_states),
        tracking_checks.tracking(
            float(norm[worst]),
            float(t_grid[worst]),
            scenario.integrator,
            scenario.dt,
            tol=tracking_tolerance(scenario),
        ),
    )
    # Warnings of the engine calls that report none of their own (terms, energies, the
    # round trip) are caught here, so the warnings check sees every MuJoCo call of the run.
    with mujoco_model.warning_texts() as other_warnings:
        depth_checks, depth = verification_depth(
            scenario, model=model, facts=facts, pin_model=pin_model, states=states,
            tau_analytic=tau_analytic, tau_rnea=tau_rnea, run_=run_, ctrl=controls.ctrl, path=path,
        )  # fmt: skip
    found = inverse_warnings + run_.warnings + tuple(dict.fromkeys(other_warnings))
    check_list = (*check_list, warning_checks.mujoco_warnings(found))
    return Results(
        settings=Settings(
            scenario=scenario.name,
            title=scenario.title,
            dt=scenario.dt,
            integrator=scenario.integrator,
            elbow=scenario.elbow,
            controls="analytic torque at each step's midpoint, held over the step",
            profile=scenario.profile,
            switch_times=tuple(float(ts) for ts in path.switch_times),
        ),
        checks=check_list + depth_checks,
        table=book_table(path, arm, elbow=scenario.elbow),
        tracking=Tracking(
            max_error_m=float(norm.max()),
            rms_error_m=float(np.sqrt(np.mean(norm**2))),
            final_error_m=float(norm[-1]),
            max_cross_track_m=float(np.abs(cross).max()),
            max_along_track_m=float(np.abs(along).max()),
        ),
        environment=provenance.environment(model_path),
        series=Series(
            t=t_grid,
            p_cmd=p_cmd,
            p_sim=run_.site,
            p_elbow=kinematics.forward(states.theta[:n], arm)[0],
            cross_track=cross,
            along_track=along,
            error=norm,
            theta=states.theta[:n],
            omega=states.omega[:n],
            alpha=states.alpha[:n],
            tau_analytic=tau_analytic[:n],
            tau_rnea=tau_rnea[:n],
            tau_mujoco=tau_mujoco[:n],
            parts={name: getattr(parts, name)[:n] for name in closed_form.PART_NAMES},
        ),
        warnings=feasible.warnings,
        **depth,
    )


def verification_depth(
    scenario: Scenario,
    *,
    model: mujoco_model.Model,
    facts: ArmFacts,
    pin_model: pinocchio_model.Model,
    states: trajectory.JointTrajectory,
    tau_analytic: FloatArray,
    tau_rnea: FloatArray,
    run_: mujoco_sim.Rollout,
    ctrl: FloatArray,
    path: StraightLinePath,
) -> tuple[tuple[Check, ...], dict[str, Any]]:
    """Term by term, the book's printed equations, the energy balance, the convergence study.

    The book's terms and the point-mass energy use the scenario's parameters, so a model
    that is not the scenario's arm fails the term it spoils; the printed equations and
    the convergence study's torques use the model's, like RNEA and the simulation. The
    study runs at timesteps near convergence.QUICK_DTS that divide the task's switch times
    (exactly those for Example 3A; `python -m validate convergence` runs all DTS).

    Returns:
        (checks, fields): the checks, and the Results fields convergence, energy, terms
        and equations.
    """
    q, qd = states.theta, states.omega
    mj_terms, passive = mujoco_model.dynamics_terms(model, q, qd)
    comparison = terms.compare(
        states.t,
        closed_form.terms(q, qd, scenario.arm),
        {"Pinocchio": pinocchio_model.dynamics_terms(pin_model, q, qd), "MuJoCo": mj_terms},
        passive=passive,
        tau=tau_analytic,
        alpha=states.alpha,
        trip=mujoco_model.round_trip(model, q, qd, tau_analytic),
    )
    printed = equations.evaluate(
        q, qd, states.alpha, facts.arm, tau_rnea=tau_rnea, tolerance=tolerances.EQUATIONS.value
    )
    balance = energy.balance(
        run_.t, run_.qpos, run_.qvel, ctrl, arm=scenario.arm,
        mujoco_energy=mujoco_model.energies(model, run_.qpos, run_.qvel),
    )  # fmt: skip
    dts = convergence.study_dts(path, scenario.dt)
    study = convergence.run(model, path, facts.arm, elbow=scenario.elbow, dts=dts)
    found = (
        *terms.checks_of(comparison, facts, scenario.arm),
        equations.check_of(printed),
        *energy.checks_of(balance, dt=scenario.dt),
        *convergence.checks_of(study),
    )
    fields = {"convergence": study, "energy": balance, "terms": comparison, "equations": printed}
    return found, fields


def convergence_study(scenario: Scenario, *, model_path: Path) -> StudyResults:
    """The full convergence study (every variant at every timestep of convergence.DTS).

    Raises:
        ValidateError: bad model file, or a task the arm cannot follow.
    """
    model = mujoco_arm.load(model_path)
    facts = mujoco_arm.facts(model)
    path = scenario.path
    study = convergence.run(model, path, facts.arm, elbow=scenario.elbow)
    return StudyResults(
        scenario=scenario.name,
        title=scenario.title,
        elbow=scenario.elbow,
        study=study,
        checks=convergence.checks_of(study),
        environment=provenance.environment(model_path),
    )


def tracking_tolerance(scenario: Scenario) -> Tolerance:
    """Example 3A's bound, or 2 C dt^2 with the C the scenario declares it measured."""
    if scenario.tracking_error_constant is None:
        return tolerances.TRACKING
    return tolerances.tracking_tolerance(
        scenario.tracking_error_constant, scenario.dt, scenario=scenario.name
    )


def book_table(path: StraightLinePath, arm: Arm, *, elbow: str) -> tuple[TableRow, ...]:
    """The book-style table at TABLE_TIMES (scaled to the duration), both sides of a switch.

    Returns:
        Rows in time order; at a switch time the left-side row comes first.
    """
    times: list[float] = []
    sides: list[int] = []
    labels: list[str | None] = []
    scale = path.duration / TABLE_TIMES[-1]
    for t in (scale * x for x in TABLE_TIMES):
        if any(np.isclose(t, ts, rtol=0, atol=1e-12) for ts in path.switch_times):
            ts = min(path.switch_times, key=lambda s: abs(s - t))
            times += [ts, ts]
            sides += [-1, 1]
            labels += ["left", "right"]
        else:
            # At the end of the move the only side is the left one.
            times.append(t)
            sides.append(-1 if t >= path.duration else 1)
            labels.append(None)
    motion = trajectory.sample(path, arm, elbow=elbow, t=times, side=sides)
    tau = closed_form.torques(motion.theta, motion.omega, motion.alpha, arm).total
    return tuple(
        TableRow(
            t=float(motion.t[k]),
            side=labels[k],
            y=float(motion.path.p[k, 1]),
            theta1=float(motion.theta[k, 0]),
            theta2=float(motion.theta[k, 1]),
            omega1=float(motion.omega[k, 0]),
            omega2=float(motion.omega[k, 1]),
            alpha1=float(motion.alpha[k, 0]),
            alpha2=float(motion.alpha[k, 1]),
            tau1=float(tau[k, 0]),
            tau2=float(tau[k, 1]),
        )
        for k in range(len(times))
    )
