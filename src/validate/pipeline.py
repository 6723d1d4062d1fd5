"""The whole chain for one scenario: model -> plan -> torques three ways -> simulation,
then a loop over the stages of checks (:mod:`validate.checks.stage`) -> Results.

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
from validate.checks import audit as audit_checks
from validate.checks import conditioning, convergence, stability, study_warp
from validate.checks import warnings as warning_checks
from validate.checks.audit import AuditStage
from validate.checks.check import Check
from validate.checks.convergence import ConvergenceStage, ConvergenceStudy
from validate.checks.energy import EnergyStage
from validate.checks.equations import EquationsStage
from validate.checks.stage import Evidence, Rerun, Stage
from validate.checks.terms import TermsStage
from validate.checks.torques import TorqueStage
from validate.checks.tracking import TrackingError, TrackingStage
from validate.crosscheck import parser_finding
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim, pinocchio_model
from validate.engines.engine import DEFAULT, engine_settings
from validate.engines.engine import get as engine_of
from validate.errors import ValidateError
from validate.progress import Progress, none
from validate.results import IdentifiedArm, Results, Series, Settings, StudyResults, TableRow
from validate.task import feasibility, plan, trajectory
from validate.task.budget import refuse_beyond_memory, refuse_too_fine
from validate.task.path import StraightLinePath
from validate.task.scenario import Scenario

# The book's table (which the source breaks off before printing) at these times [s].
TABLE_TIMES = tuple(round(0.1 * k, 1) for k in range(11))


# The stages of a run, in the order their checks are listed. The warnings and stability
# checks follow the core stages: they judge every MuJoCo call and simulation of the run,
# the later stages' included.
CORE_STAGES: tuple[Stage, ...] = (AuditStage(), TorqueStage(), TrackingStage())
DEPTH_STAGES: tuple[Stage, ...] = (
    TermsStage(),
    EquationsStage(),
    EnergyStage(),
    ConvergenceStage(),
)
# A run's timesteps, as fractions of its dt (the run and its reruns); its progress steps:
# those runs, then each stage of checks.
RUN_DTS = (1, 1 / 2, 1 / 4)
RUN_STEPS = len(RUN_DTS) + len(CORE_STAGES) + len(DEPTH_STAGES)


def run(
    scenario: Scenario, *, model_path: Path, engine: str = "mujoco", progress: Progress = none
) -> Results:
    """Runs every check of the scenario on the model.

    Args:
        scenario: What to check and how to simulate it.
        model_path: The MJCF file of the arm.
        engine: An `--engine` choice (:data:`validate.engines.engine.NAMES`): MuJoCo C,
            or MuJoCo Warp, which then simulates and computes the inverse-dynamics
            torques (the depth stages still use MuJoCo C).
        progress: Told each simulation and each stage of checks as it starts.

    Raises:
        ValidateError: bad model file, a task the arm cannot follow, or one whose switch
            times leave the convergence study too few steps to fit its orders.
    """
    feasible = feasibility.check(scenario)
    convergence.require_quick_study(scenario.path, scenario.arm, scenario.dt)
    conditioning.refuse_unmeetable(scenario)  # a bound the open loop makes unmeetable
    evidence = gather(scenario, model_path=model_path, engine=engine, progress=progress)
    info = evidence.engine.info()
    # Warnings of the engine calls that report none of their own (terms, energies, the
    # round trip) are caught here, so the warnings check sees every MuJoCo call of the run.
    results: dict[Stage, Any] = {}
    with mujoco_model.warning_texts() as texts:
        for k, stage in enumerate((*CORE_STAGES, *DEPTH_STAGES)):
            progress(_stage_name(stage), len(RUN_DTS) + k, RUN_STEPS)
            results[stage] = stage.run(evidence)
    rerun_warnings = tuple(
        f"{w} (in the rerun at dt = {r.dt:g} s)"
        for r in evidence.reruns
        for w in r.rollout.warnings
    )
    studies = [r for r in results.values() if isinstance(r, ConvergenceStudy)]
    found = (
        evidence.inverse_warnings
        + evidence.rollout.warnings
        + rerun_warnings
        + tuple(w for s in studies for w in warning_checks.study_warnings(s))
        + tuple(dict.fromkeys(texts))
    )
    checks: list[Check] = []
    for stage in CORE_STAGES:
        checks += stage.checks(results[stage], evidence)
    checks.append(warning_checks.mujoco_warnings(found))
    runs = stability.evidence_runs(evidence) + [r for s in studies for r in stability.study_runs(s)]
    checks.append(stability.simulation_stable(runs))
    for stage in DEPTH_STAGES:
        checks += stage.checks(results[stage], evidence)
    tracking = next(r for r in results.values() if isinstance(r, TrackingError))
    return Results(
        settings=Settings(
            scenario=scenario.name,
            title=scenario.title,
            dt=scenario.dt,
            integrator=scenario.integrator,
            elbow=scenario.elbow,
            controls=plan.HELD_CONTROLS,
            profile=scenario.profile,
            switch_times=tuple(float(ts) for ts in scenario.path.switch_times),
            **engine_settings(info),
            **mujoco_sim.model_options(evidence.model),  # what the run's dt, integrator replace
        ),
        checks=tuple(checks),
        table=book_table(scenario.path, evidence.facts.arm, elbow=scenario.elbow),
        tracking=tracking.summary,
        environment=provenance.environment(model_path),
        series=_series(evidence, tracking),
        identified=IdentifiedArm(arm=evidence.facts.arm, masses=evidence.facts.masses),
        warnings=feasible.warnings + parser_finding.of_run(evidence, model_path),
        **{stage.field: results[stage] for stage in DEPTH_STAGES if stage.field is not None},
    )


def gather(
    scenario: Scenario, *, model_path: Path, engine: str = "mujoco", progress: Progress = none
) -> Evidence:
    """The evidence every stage reads: the model in both engines, the plan, the three
    torque computations on the plan's states, and the open-loop simulation.

    Raises:
        ValidateError: bad model file, a task the model's arm cannot follow, or a run
            this machine has not the memory for (:func:`refuse_beyond_memory`), or one
            whose reruns would be too fine (:func:`refuse_too_fine`).
    """
    refuse_too_fine(scenario)
    refuse_beyond_memory(scenario)
    model = mujoco_arm.load(model_path)
    facts = mujoco_arm.facts(model)
    try:
        run_plan = plan.build(scenario.path, facts.arm, elbow=scenario.elbow, dt=scenario.dt)
    except ValidateError as exc:
        audit = audit_checks.audit_parameters(facts.arm, scenario.arm)
        if audit.passed:
            raise
        # The task fits the scenario's arm (feasibility.check said so) but not the model's.
        raise ValidateError(
            f"the model's arm cannot follow the task because it is not the scenario's "
            f"({audit.detail}): {exc}"
        ) from None
    s = run_plan.states
    # Pinocchio's RNEA on MuJoCo's compiled parameters: no quirk of a parser can change them.
    pin_model = pinocchio_model.from_mujoco(model)
    eng = engine_of(engine)
    # On Warp all states in one launch, one per world; Warp raises no MuJoCo warnings.
    inverse = eng.inverse(model, s.theta, s.omega, s.alpha)

    # Solution verification: the same run at dt/2 and dt/4.
    dts = tuple(scenario.dt * f for f in RUN_DTS)
    ctrls = [run_plan.controls.ctrl] + [
        plan.midpoint_controls(scenario.path, facts.arm, elbow=scenario.elbow, dt=dt).ctrl
        for dt in dts[1:]
    ]
    conditioning.refuse_torques(ctrls, run_plan.t_grid)  # > mjMAXVAL on the model's arm
    study_runs: dict[str, tuple[mujoco_sim.Rollout, ...]] = {}
    study = _study_worlds(scenario, model, facts.arm) if eng.float32 else None
    # ctrl is per joint (tau1, tau2); MuJoCo takes it per actuator. On Warp the three
    # timesteps are three worlds stepping together (4 n steps, not 7 n), and the float32
    # quick study's worlds of the same integrator step with them.
    progress(f"{scenario.integrator} at dt = {', '.join(f'{dt:g}' for dt in dts)} s", 0, RUN_STEPS)
    runs = eng.simulate_refined(
        model, (s.theta[0], s.omega[0]),
        [*(mujoco_arm.controls(model, c) for c in ctrls), *(study.ctrls if study else ())],
        dts=[*dts, *(study.dts if study else ())], integrator=scenario.integrator,
    )  # fmt: skip
    if study is not None:
        runs, study_runs[scenario.integrator] = runs[: len(dts)], runs[len(dts) :]
    reruns = [Rerun(dt=dt, ctrl=c, rollout=r) for c, dt, r in zip(ctrls, dts, runs, strict=True)]
    return Evidence(
        scenario=scenario,
        facts=facts,
        plan=run_plan,
        model=model,
        pin_model=pin_model,
        parts=closed_form.torques(s.theta, s.omega, s.alpha, facts.arm),
        tau_rnea=pinocchio_model.rnea(pin_model, s.theta, s.omega, s.alpha),
        tau_mujoco=inverse.tau,
        inverse_warnings=inverse.warnings,
        rollout=runs[0],
        reruns=(reruns[1], reruns[2]),
        engine=eng,
        study_runs=study_runs,
    )


def _study_worlds(scenario: Scenario, model: mujoco_model.Model, arm: Arm) -> study_warp.Worlds:
    """The float32 quick study's worlds of the run's integrator (:mod:`study_warp`)."""
    unit = convergence.time_unit(scenario.path, scenario.arm)
    study_dts, _ = convergence.require_fit(
        scenario.path, convergence.study_dts(scenario.path, scenario.dt, unit), unit=unit
    )
    found = study_warp.worlds(model, scenario.path, arm, elbow=scenario.elbow, dts=study_dts)
    return found[scenario.integrator]


def _series(evidence: Evidence, tracking: TrackingError) -> Series:
    """The time series on the step grid that the report draws."""
    p, n = evidence.plan, evidence.plan.n_grid
    s = p.states
    return Series(
        t=p.t_grid,
        p_cmd=s.path.p[:n],
        p_sim=evidence.rollout.site,
        p_elbow=kinematics.forward(s.theta[:n], p.arm)[0],
        cross_track=tracking.cross,
        along_track=tracking.along,
        error=tracking.norm,
        theta=s.theta[:n],
        omega=s.omega[:n],
        alpha=s.alpha[:n],
        q_sim=evidence.rollout.qpos[:n],
        tau_analytic=evidence.tau_analytic[:n],
        tau_rnea=evidence.tau_rnea[:n],
        tau_mujoco=evidence.tau_mujoco[:n],
        parts={name: getattr(evidence.parts, name)[:n] for name in closed_form.PART_NAMES},
    )


def convergence_study(
    scenario: Scenario, *, model_path: Path, engine: str = "mujoco", progress: Progress = none
) -> StudyResults:
    """The full convergence study (every variant at STEP_FRACTIONS of the task's time unit),
    its order and accuracy checks, MuJoCo's warnings over all its runs and their stability.

    Args:
        scenario: The task studied. model_path: The MJCF file of the arm.
        engine: An `--engine` choice: on MuJoCo Warp (float32) the held-control variants,
            each integrator's runs at every timestep one batched launch over worlds.

    Raises:
        ValidateError: bad model file, a task the arm cannot follow, or one whose switch
            times leave too few of the study's steps to fit the orders.
    """
    dts = convergence.require_full_study(scenario.path, scenario.arm, scenario.dt)
    eng = engine_of(engine)
    unit = convergence.time_unit(scenario.path, scenario.arm)
    model = mujoco_arm.load(model_path)
    facts = mujoco_arm.facts(model)
    path = scenario.path
    study = convergence.run(
        model, path, facts.arm, elbow=scenario.elbow, dts=dts, unit=unit, engine=eng,
        progress=progress,
    )  # fmt: skip
    return StudyResults(
        scenario=scenario.name,
        title=scenario.title,
        elbow=scenario.elbow,
        study=study,
        checks=(
            *convergence.checks_of(study, path, facts.arm, elbow=scenario.elbow),
            warning_checks.mujoco_warnings(warning_checks.study_warnings(study)),
            stability.simulation_stable(stability.study_runs(study)),
        ),
        environment=provenance.environment(model_path),
        # MuJoCo C's study JSON is as it was; Warp's records the engine that ran, under
        # the keys a run's settings use.
        engine=None if eng == DEFAULT else engine_settings(eng.info()),
    )


def _stage_name(stage: Stage) -> str:
    """A stage's name for its progress: "TermsStage" -> "terms"."""
    return type(stage).__name__.removesuffix("Stage").lower() + " checks"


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
