"""The whole chain for one scenario: model -> torques three ways -> simulation -> checks.

The arm's parameters come from the compiled model (the one source of them); the
scenario's declared parameters are what the model audit holds the model to.
"""

from __future__ import annotations

import hashlib
import platform
from importlib import metadata, resources
from pathlib import Path
from typing import Any

import numpy as np

import validate
from validate import (
    analytic,
    checks,
    convergence,
    energy,
    equations,
    feasibility,
    kinematics,
    simulate,
    terms,
    trajectory,
)
from validate.arrays import FloatArray
from validate.engines import mujoco_engine, mujoco_sim, pinocchio_engine
from validate.errors import ValidateError
from validate.facts import ModelFacts
from validate.path import StraightLinePath
from validate.results import Environment, Results, Series, Settings, TableRow, Tracking
from validate.scenario import Arm, Scenario

# The book's table (which the source breaks off before printing) at these times [s].
TABLE_TIMES = tuple(round(0.1 * k, 1) for k in range(11))


def default_model_path() -> Path:
    """The shipped models/twolink.xml: inside the installed package, or the source tree."""
    packaged = resources.files("validate") / "models" / "twolink.xml"
    if packaged.is_file():
        return Path(str(packaged))
    # An editable install leaves the model at the repository root.
    return Path(__file__).resolve().parents[2] / "models" / "twolink.xml"


def run(scenario: Scenario, *, model_path: Path) -> Results:
    """Runs every check of the scenario on the model.

    Args:
        scenario: What to check and how to simulate it.
        model_path: The MJCF file of the arm.

    Raises:
        ValidateError: bad model file, or a task the arm cannot follow.
    """
    feasible = feasibility.check(scenario)
    model = mujoco_engine.load(model_path)
    facts = mujoco_engine.facts(model)
    arm = facts.arm
    path = StraightLinePath.from_scenario(scenario)
    t_grid = simulate.step_grid(path, scenario.dt)

    # The states of the cross-check: every step time, plus the left side of each switch.
    # Planned first, so an infeasible path is refused at the first step time it fails.
    t_states = np.concatenate([t_grid, path.switch_times])
    sides = np.concatenate([np.ones_like(t_grid), -np.ones(len(path.switch_times))])
    audit = checks.audit_parameters(arm, scenario.arm)
    try:
        states = trajectory.plan(path, arm, elbow=scenario.elbow, t=t_states, side=sides)
    except ValidateError as exc:
        if audit.passed:
            raise
        # The task fits the scenario's arm (feasibility.check said so) but not the model's.
        raise ValidateError(
            f"the model's arm cannot follow the task because it is not the scenario's "
            f"({audit.detail}): {exc}"
        ) from None
    plan = simulate.midpoint_controls(path, arm, elbow=scenario.elbow, dt=scenario.dt)
    parts = analytic.torques(states.theta, states.omega, states.alpha, arm)
    tau_analytic = parts.total
    tau_mujoco, inverse_warnings = mujoco_engine.inverse_dynamics(
        model, states.theta, states.omega, states.alpha
    )
    pin_model = pinocchio_engine.load(model_path, gravity=np.array(facts.gravity))
    tau_rnea = pinocchio_engine.rnea(pin_model, states.theta, states.omega, states.alpha)

    run_ = mujoco_sim.simulate(
        model,
        states.theta[0],
        states.omega[0],
        plan.ctrl,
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

    check_list: tuple[checks.Check, ...] = (
        audit,
        checks.audit_assumptions(facts),
        checks.torque_agreement("RNEA", tau_analytic, tau_rnea, t_states),
        checks.torque_agreement("mj_inverse", tau_analytic, tau_mujoco, t_states),
        checks.tracking(
            float(norm[worst]),
            float(t_grid[worst]),
            scenario.integrator,
            scenario.dt,
            tol=tracking_tolerance(scenario),
        ),
    )
    # Warnings of the engine calls that report none of their own (terms, energies, the
    # round trip) are caught here, so the warnings check sees every MuJoCo call of the run.
    with mujoco_engine.warning_texts() as other_warnings:
        depth_checks, depth = verification_depth(
            scenario, model=model, facts=facts, pin_model=pin_model, states=states,
            tau_analytic=tau_analytic, tau_rnea=tau_rnea, run_=run_, ctrl=plan.ctrl, path=path,
        )  # fmt: skip
    found = inverse_warnings + run_.warnings + tuple(dict.fromkeys(other_warnings))
    check_list = (*check_list, checks.mujoco_warnings(found))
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
        environment=environment(model_path),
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
            parts={name: getattr(parts, name)[:n] for name in analytic.PART_NAMES},
        ),
        warnings=feasible.warnings,
        **depth,
    )


def verification_depth(
    scenario: Scenario,
    *,
    model: mujoco_engine.Model,
    facts: ModelFacts,
    pin_model: pinocchio_engine.Model,
    states: trajectory.JointTrajectory,
    tau_analytic: FloatArray,
    tau_rnea: FloatArray,
    run_: mujoco_sim.Rollout,
    ctrl: FloatArray,
    path: StraightLinePath,
) -> tuple[tuple[checks.Check, ...], dict[str, Any]]:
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
    mj_terms, passive = mujoco_engine.dynamics_terms(model, q, qd)
    comparison = terms.compare(
        states.t,
        terms.analytic_terms(q, qd, scenario.arm),
        {"Pinocchio": pinocchio_engine.dynamics_terms(pin_model, q, qd), "MuJoCo": mj_terms},
        passive=passive,
        tau=tau_analytic,
        alpha=states.alpha,
        trip=mujoco_engine.round_trip(model, q, qd, tau_analytic),
    )
    printed = equations.evaluate(
        q, qd, states.alpha, facts.arm, tau_rnea=tau_rnea, tolerance=checks.EQUATIONS.value
    )
    balance = energy.balance(
        run_.t, run_.qpos, run_.qvel, ctrl, arm=scenario.arm,
        mujoco_energy=mujoco_engine.energies(model, run_.qpos, run_.qvel),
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


def convergence_study(scenario: Scenario, *, model_path: Path) -> convergence.StudyResults:
    """The full convergence study (every variant at every timestep of convergence.DTS).

    Raises:
        ValidateError: bad model file, or a task the arm cannot follow.
    """
    model = mujoco_engine.load(model_path)
    facts = mujoco_engine.facts(model)
    path = StraightLinePath.from_scenario(scenario)
    study = convergence.run(model, path, facts.arm, elbow=scenario.elbow)
    return convergence.StudyResults(
        scenario=scenario.name,
        title=scenario.title,
        elbow=scenario.elbow,
        study=study,
        checks=convergence.checks_of(study),
        environment=environment(model_path),
    )


def tracking_tolerance(scenario: Scenario) -> checks.Tolerance:
    """Example 3A's bound, or 2 C dt^2 with the C the scenario declares it measured."""
    if scenario.tracking_error_constant is None:
        return checks.TRACKING
    return checks.tracking_tolerance(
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
    motion = trajectory.plan(path, arm, elbow=elbow, t=times, side=sides)
    tau = analytic.torques(motion.theta, motion.omega, motion.alpha, arm).total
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


def environment(model_path: Path) -> Environment:
    """Versions and the model file's hash."""
    return Environment(
        validate=validate.__version__,
        python=platform.python_version(),
        numpy=np.__version__,
        mujoco=metadata.version("mujoco"),
        pinocchio=metadata.version("pin"),
        platform=f"{platform.system()} {platform.machine()}",
        model_path=str(model_path),
        model_sha256=hashlib.sha256(model_path.read_bytes()).hexdigest(),
    )
