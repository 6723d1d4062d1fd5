"""`track`: Example 3A's question for a real robot. Its frame is moved along a straight
line by exact inverse kinematics; Pinocchio's RNEA on the URDF gives the torques, held
at each step's midpoint; MuJoCo, driven open loop by them, must keep the frame on the
line, with an error that is the integrator's alone.

The evidence, in the order of the checks:

1. parity: the simulated model against the URDF (`crosscheck`, `--against` when the
   simulated file is another), so a mismatch is named by body before any tracking;
2. the torques three ways on the plan's states: RNEA, CRBA q'' + nonLinearEffects, and
   MuJoCo's `mj_inverse` on the simulated model;
3. tracking of the frame's position and orientation, and its solution verification at
   dt/2 and dt/4 (:mod:`validate.checks.verification`, as for the book's arm);
4. the energy balance (:mod:`validate.checks.energy`, as for the book's arm), with
   Pinocchio's energy of the URDF in place of the book's point-mass energy;
5. MuJoCo's warnings and the runs' stability (the book's arm's checks).

Before any of it the task is judged feasible (:mod:`validate.robot.feasibility`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from validate import provenance
from validate.arrays import FloatArray, IntArray
from validate.checks import precision, robot_checks, stability, tolerances, verification
from validate.checks import warnings as warning_checks
from validate.checks.check import Check
from validate.checks.robot_checks import RERUNS
from validate.checks.tolerances_float32 import open_loop_growth
from validate.checks.verification import Refinement
from validate.crosscheck import erd, meshes
from validate.crosscheck import inverse as parity
from validate.crosscheck.states import model_format
from validate.engines import mujoco_model, mujoco_robot, pinocchio_robot
from validate.engines.engine import DEFAULT, Engine, engine_settings
from validate.engines.frames import pinocchio_size
from validate.engines.runs import Rollout
from validate.errors import ValidateError
from validate.robot import feasibility, ik
from validate.task import plan
from validate.task.line import CartesianLine
from validate.task.track import MOVE_SHARE, STARTS, Track
from validate.track_results import TrackResults, TrackSeries, TrackSettings


def run(
    task: Track, *, urdf: Path, package_dirs: tuple[Path, ...] = (), engine: Engine = DEFAULT
) -> TrackResults:
    """Runs `task` on the robot of `urdf` (and the simulated model `task.model`, if any),
    simulated and its inverse dynamics computed by `engine` (MuJoCo C by default).

    Raises:
        ValidateError: an unreadable file, an unknown frame or joint, or a task that is not
            feasible (limits, effort, singularity, out of reach).
    """
    name = urdf.stem
    default_frame, default_q0 = STARTS.get(name, (None, None))
    robot = pinocchio_robot.load(urdf, task.frame or default_frame)
    feasibility.has_mass(robot)
    reach = pinocchio_size(robot.model).reach
    data = robot.model.createData()
    length = float(f"{MOVE_SHARE * reach:.1g}")

    def plan_line(theta0: FloatArray) -> tuple[CartesianLine, ik.Redundancy]:
        p0, _ = pinocchio_robot.pose(robot, data, theta0)
        redundancy = ik.resolve(robot, theta0, active=task.active)
        move = ik.planned_move(redundancy, task.move, length)
        return CartesianLine(p0, move, task.duration, task.profile), redundancy

    q0 = task.q0 or default_q0
    if q0 is None:
        theta0 = feasibility.choose_start(robot, plan_line, reach=reach)
    else:
        theta0 = feasibility.start(robot, q0)
    line, redundancy = plan_line(theta0)
    p0 = line.start
    dt = task.dt
    grids = [plan.step_grid(line, dt / k) for k in (1, *RERUNS)]
    mids = [0.5 * (g[:-1] + g[1:]) for g in grids]
    # One IK pass over every time the run needs, each solved from its neighbour's answer.
    times = np.concatenate([grids[0], line.switch_times, *mids])
    sides = np.concatenate(
        [
            np.ones(len(grids[0])),
            -np.ones(len(line.switch_times)),
            np.ones(sum(len(m) for m in mids)),
        ]
    )
    n_states = len(grids[0]) + len(line.switch_times)
    motion = ik.solve(
        robot, line, redundancy, theta0, times, side=sides, reach=reach,
        singular_values=np.arange(len(times)) < n_states,  # feasibility reads the states'
    )  # fmt: skip
    cuts = np.cumsum([n_states, *(len(m) for m in mids)])[:-1]
    states, *held = (_rows(motion, part) for part in np.split(np.arange(len(times)), cuts))
    ctrls = [
        pinocchio_robot.with_damping(
            robot, pinocchio_robot.rnea(robot, m.theta, m.omega, m.alpha), m.omega
        )
        for m in held
    ]
    found = feasibility.judge(robot, states, ctrls[0], reach=reach)  # refuses the infeasible

    model_path = Path(task.model) if task.model else urdf
    sim = _simulated(model_path, robot, package_dirs, free_space=not task.model)
    perm = _permutation(sim.joints, robot.names, model_path, urdf)
    grid_n = len(grids[0])
    rate = mujoco_robot.damping_rate(sim.model, states.theta[:grid_n][:, perm])
    feasibility.stable_step(
        rate, grids[0], dt=dt, integrator=task.integrator,
        times=(task.duration, *line.switch_times),
    )  # fmt: skip
    check_list: list[Check] = []
    against = urdf if task.model else None
    found_parity = parity.run(model_path, package_dirs=package_dirs, against=against)
    check_list += found_parity.checks

    torques = robot_checks.three_ways(robot, sim, perm, states, engine)
    # The file's effects the parity found, but for the contacts a free-space load took off.
    explained = tuple(
        e for e in found_parity.explained_by if not (e == "contacts" and not task.model)
    )
    check_list += robot_checks.torques(
        robot, torques, perm, two_files=against is not None, explained_by=explained,
        engine=engine,
    )  # fmt: skip
    runs = list(
        engine.simulate_refined(
            sim.model, (theta0[perm], np.zeros(robot.nv)), [c[:, perm] for c in ctrls],
            integrator=task.integrator, dts=[dt / k for k in (1, *RERUNS)],
            site=mujoco_robot.SITE, axes=3,
        )
    )  # fmt: skip
    commanded = line.sample(grids[0]).p
    errors = [r.site[::k] - commanded for k, r in zip((1, *RERUNS), runs, strict=True)]
    _, planned = mujoco_robot.frames(sim.model, states.theta[:grid_n][:, perm])
    turns = [
        _turns(sim.model, r.qpos[::k], planned) for k, r in zip((1, *RERUNS), runs, strict=True)
    ]
    steps = RERUNS[-1] * (len(grids[0]) - 1)
    scale = max(line.position_scale, reach)
    g = abs(float(pinocchio_robot.gravity(robot)[2]))
    growth = open_loop_growth(task.duration, reach, g)  # an inverted pendulum of the reach
    # On float64 the runs are judged against the floor the open-loop task grows round-off
    # to; float32's floors are their own (as for the book's arm).
    grown = None if engine.float32 else tolerances.open_loop_floor(scale, steps, growth).value

    def refined(runs: Sequence[FloatArray], quantity: str, unit: str, over: float) -> Refinement:
        """The solution verification of `runs`, floors in [m] over `over` ([m] or [m/rad]);
        against a verification's floor where a float32 engine's reruns reached its own."""

        def at(floor: float) -> Refinement:
            return verification.refine(
                (runs[0], runs[1], runs[2]),
                quantity=quantity,
                unit=unit,
                dts=(dt, dt / RERUNS[0], dt / RERUNS[1]),
                expected_order=verification.TRACKING_ORDER[task.integrator],
                floor=floor / over,
                amplified_floor=None if grown is None else grown / over,
            )

        r = at(precision.state_floor(engine, scale, steps))
        if precision.floor_reached(engine, r, scale=scale / over, steps=steps) is None:
            return r
        return at(precision.verification_floor(scale, steps))

    refinement = refined(errors, "frame position error", "m", 1.0)
    # A turn's round-off as the position's at the reach (the orientation tolerance's lever).
    turn_refinement = refined(turns, "frame orientation error", "rad", reach)
    tol = tolerances.track_tolerance(task.tracking_tolerance, reach)
    norm = np.linalg.norm(errors[0], axis=1)
    angle = np.linalg.norm(turns[0], axis=1)
    alike = against is not None and found_parity.passed
    drift = (
        _written_drift(sim, held[-1], perm, runs[-1], dt / RERUNS[-1], task, engine)
        if alike
        else 0.0
    )
    check_list += robot_checks.tracking(
        norm, angle, (refinement, turn_refinement), tol, reach, grids[0], task, line,
        scale=scale, growth=growth, allowance=drift, engine=engine,
    )  # fmt: skip
    check_list += robot_checks.energy_balance(
        sim, robot, perm, runs, ctrls, dt, task.integrator, alike=alike, engine=engine
    )
    check_list = robot_checks.damping_cause(check_list, float(rate.max()), task, line)
    found_warnings = tuple(
        f"{w} (in the run at dt = {dt / k:g} s)"
        for k, r in zip((1, *RERUNS), runs, strict=True)
        for w in r.warnings
    )
    check_list.append(warning_checks.mujoco_warnings(found_warnings))
    check_list.append(
        stability.simulation_stable(
            [
                (f"the run at dt = {dt / k:g} s", r.divergence)
                for k, r in zip((1, *RERUNS), runs, strict=True)
            ]
        )
    )
    notes = []
    if sim.removed:
        notes.append(
            f"the model's {len(sim.removed)} actuators ({', '.join(sim.removed[:4])}"
            f"{', ...' if len(sim.removed) > 4 else ''}) were replaced by one motor per joint: "
            "track drives joint torques"
        )
    if sim.warnings:
        # About the file, not a run: MuJoCo compiled it and says what it made of it.
        notes.append("MuJoCo's compile warnings: " + "; ".join(dict.fromkeys(sim.warnings)))
    if sim.switched_off:
        notes.append(
            "a free-space move: MuJoCo's load of the URDF had its "
            + " and its ".join(sim.switched_off)
            + " switched off (RNEA has no term for them; pass the file as --model to keep them)"
        )
    contacts = torques.inverse.contact_states
    if contacts:
        notes.append(f"{contacts} of {len(states.t)} planned states have a contact")
    tau_states, crba, inv = torques.rnea, torques.crba, torques.inverse.tau
    series = TrackSeries(
        t=grids[0],
        error=norm,
        angle=angle,
        theta=states.theta[:grid_n],
        tau=tau_states[:grid_n],
        tau_crba_gap=np.abs(crba - tau_states).max(axis=1)[:grid_n],
        tau_mj_gap=np.abs(inv - tau_states[:, perm]).max(axis=1)[:grid_n],
        deviation=errors[0] @ line.frame.T,
    )
    settings = TrackSettings(
        robot=task.robot,
        urdf=str(urdf),
        model=str(model_path),
        frame=robot.frame,
        names=robot.names,
        q0=tuple(float(x) for x in theta0),
        move=(float(line.move[0]), float(line.move[1]), float(line.move[2])),
        start=(float(p0[0]), float(p0[1]), float(p0[2])),
        duration=task.duration,
        profile=task.profile.kind,
        accel_time=task.profile.accel_time,
        switch_times=tuple(float(x) for x in line.switch_times),
        dt=dt,
        integrator=task.integrator,
        controls=plan.HELD_CONTROLS.replace(
            "analytic",
            "RNEA + D q' (the URDF's joint damping)"
            if np.any(pinocchio_robot.damping(robot))
            else "RNEA",
        ),
        equations=redundancy.equations,
        active=redundancy.active,
        locked=redundancy.locked,
        reach=reach,
        removed_actuators=sim.removed,
        **engine_settings(engine.info()),
    )
    return TrackResults(
        settings=settings,
        feasibility=found,
        checks=tuple(check_list),
        max_error_m=float(norm.max()),
        max_orientation_error_rad=float(angle.max()),
        refinement=refinement,
        parity_verdict=found_parity.verdict(),
        notes=tuple(notes),
        series=series,
        environment=provenance.environment(model_path),
        urdf_sha256=provenance.sha256(urdf),
    )


def _written_drift(
    sim: mujoco_robot.Simulated,
    held: ik.Motion,
    perm: IntArray,
    finest: Rollout,
    dt: float,
    task: Track,
    engine: Engine,
) -> float:
    """How far apart [m] the frame ends up when the simulated file is driven by its own
    inverse dynamics (the engine's, at the same held states) rather than by the URDF's
    RNEA, on the finest run: the drift of two files the parity found alike within their
    written precision, which the tracking error may keep as dt -> 0."""
    own = engine.inverse(
        sim.model, held.theta[:, perm], held.omega[:, perm], held.alpha[:, perm]
    ).tau
    (run,) = engine.simulate_refined(
        sim.model, (finest.qpos[0], np.zeros(sim.model.nv)), [own],
        integrator=task.integrator, dts=[dt], site=mujoco_robot.SITE, axes=3,
    )  # fmt: skip
    return float(np.nanmax(np.linalg.norm(run.site - finest.site, axis=1)))


def _rows(motion: ik.Motion, index: IntArray) -> ik.Motion:
    return ik.Motion(*(getattr(motion, f)[index] for f in motion.__dataclass_fields__))


def _simulated(
    path: Path, robot: pinocchio_robot.Robot, package_dirs: tuple[Path, ...], *, free_space: bool
) -> mujoco_robot.Simulated:
    """The simulated model: a URDF without the meshes MuJoCo cannot decode (as
    `crosscheck` compiles it), an MJCF as written; motors and the frame's site added.
    The robot's own URDF (no --model) is loaded for free space: contacts and dry friction
    off, each named (:mod:`validate.engines.mujoco_robot`)."""
    text = None
    if model_format(path) == "urdf":
        stripped = meshes.without_unreadable_meshes(path)
        raw = path.read_text("utf-8") if stripped is None else stripped[0]
        text = mujoco_model.resolve_packages(raw, (*package_dirs, *erd.package_dirs()))
    return mujoco_robot.load(
        path,
        text=text,
        parent_joint=robot.parent_joint,
        placement=robot.placement,
        free_space=free_space,
    )


def _permutation(mj: tuple[str, ...], pin: tuple[str, ...], model: Path, urdf: Path) -> IntArray:
    """Index of each MuJoCo joint in the URDF's order (x[:, perm] is in MuJoCo's order)."""
    if sorted(mj) != sorted(pin):
        only = sorted(set(mj) ^ set(pin))
        raise ValidateError(
            f"{model} and {urdf} do not name the same joints (only one has {', '.join(only[:4])}): "
            "track matches them by name"
        )
    return np.array([pin.index(n) for n in mj])


def _turns(model: Any, qpos: FloatArray, planned: FloatArray) -> FloatArray:
    """The frame's rotation away from its planned orientation (`planned`, (n, 3, 3): the
    start's, held, for a pose IK) as a rotation vector [rad], shape (n, 3); NaN rows for
    non-finite states."""
    _, rotation = mujoco_robot.frames(model, qpos)
    return np.array(
        [
            pinocchio_robot.log3(p @ r.T) if np.all(np.isfinite(r)) else np.full(3, np.nan)
            for p, r in zip(planned, rotation, strict=True)
        ]
    )
