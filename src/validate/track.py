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
from validate.crosscheck import erd, meshes
from validate.crosscheck import inverse as parity
from validate.crosscheck.states import model_format
from validate.engines import mujoco_model, mujoco_robot, pinocchio_robot
from validate.engines.engine import DEFAULT, Engine, engine_settings
from validate.engines.frames import pinocchio_size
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
    reach = pinocchio_size(robot.model).reach
    data = robot.model.createData()
    move = task.move or (0.0, 0.0, float(f"{MOVE_SHARE * reach:.1g}"))

    def plan_line(theta0: FloatArray) -> tuple[CartesianLine, ik.Redundancy]:
        p0, _ = pinocchio_robot.pose(robot, data, theta0)
        line = CartesianLine(p0, np.array(move, dtype=float), task.duration, task.profile)
        return line, ik.resolve(robot, theta0, active=task.active)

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
    motion = ik.solve(robot, line, redundancy, theta0, times, side=sides, reach=reach)
    n_states = len(grids[0]) + len(line.switch_times)
    cuts = np.cumsum([n_states, *(len(m) for m in mids)])[:-1]
    states, *held = (_rows(motion, part) for part in np.split(np.arange(len(times)), cuts))
    ctrls = [pinocchio_robot.rnea(robot, m.theta, m.omega, m.alpha) for m in held]
    found = feasibility.judge(robot, states, ctrls[0], reach=reach)  # refuses the infeasible

    model_path = Path(task.model) if task.model else urdf
    sim = _simulated(model_path, robot, package_dirs)
    perm = _permutation(sim.joints, robot.names, model_path, urdf)
    check_list: list[Check] = []
    against = urdf if task.model else None
    found_parity = parity.run(model_path, package_dirs=package_dirs, against=against)
    check_list += found_parity.checks

    torques = robot_checks.three_ways(robot, sim, perm, states, engine)
    check_list += robot_checks.torques(
        robot, torques, perm, two_files=against is not None,
        explained_by=found_parity.explained_by, engine=engine,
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
    angles = [_angles(sim.model, r.qpos[::k]) for k, r in zip((1, *RERUNS), runs, strict=True)]
    steps = RERUNS[-1] * (len(grids[0]) - 1)
    scale = max(line.position_scale, reach)
    g = abs(float(pinocchio_robot.gravity(robot)[2]))
    growth = open_loop_growth(task.duration, reach, g)  # an inverted pendulum of the reach
    # On float64 the runs are judged against the floor the open-loop task grows round-off
    # to; float32's floors are their own (as for the book's arm).
    grown = None if engine.float32 else tolerances.open_loop_floor(scale, steps, growth).value

    def refine(floor: float) -> verification.Refinement:
        return verification.refine(
            (errors[0], errors[1], errors[2]),
            quantity="frame position error",
            unit="m",
            dts=(dt, dt / RERUNS[0], dt / RERUNS[1]),
            expected_order=verification.TRACKING_ORDER[task.integrator],
            floor=floor,
            amplified_floor=grown,
        )

    refinement = refine(precision.state_floor(engine, scale, steps))
    if precision.floor_reached(engine, refinement, scale=scale, steps=steps) is not None:
        # The reruns reached float32's floor: judged against a verification's floor.
        refinement = refine(precision.verification_floor(scale, steps))
    tol = tolerances.track_tolerance(task.tracking_tolerance, reach)
    norm = np.linalg.norm(errors[0], axis=1)
    check_list += robot_checks.tracking(
        norm, angles[0], refinement, tol, reach, grids[0], task, line, scale=scale,
        growth=growth, engine=engine,
    )  # fmt: skip
    check_list += robot_checks.energy_balance(
        sim, robot, perm, runs, ctrls, dt, task.integrator, engine
    )
    found_warnings = tuple(sim.warnings) + tuple(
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
    contacts = torques.inverse.contact_states
    if contacts:
        notes.append(f"{contacts} of {len(states.t)} planned states have a contact")
    grid_n = len(grids[0])
    tau_states, crba, inv = torques.rnea, torques.crba, torques.inverse.tau
    series = TrackSeries(
        t=grids[0],
        error=norm,
        angle=angles[0],
        theta=states.theta[:grid_n],
        tau=tau_states[:grid_n],
        tau_crba_gap=np.abs(crba - tau_states).max(axis=1)[:grid_n],
        tau_mj_gap=np.abs(inv - tau_states[:, perm]).max(axis=1)[:grid_n],
    )
    settings = TrackSettings(
        robot=task.robot,
        urdf=str(urdf),
        model=str(model_path),
        frame=robot.frame,
        names=robot.names,
        q0=tuple(float(x) for x in theta0),
        move=(float(move[0]), float(move[1]), float(move[2])),
        start=(float(p0[0]), float(p0[1]), float(p0[2])),
        duration=task.duration,
        profile=task.profile.kind,
        accel_time=task.profile.accel_time,
        switch_times=tuple(float(x) for x in line.switch_times),
        dt=dt,
        integrator=task.integrator,
        controls=plan.HELD_CONTROLS.replace("analytic", "RNEA"),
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
        max_orientation_error_rad=float(angles[0].max()),
        refinement=refinement,
        parity_verdict=found_parity.verdict(),
        notes=tuple(notes),
        series=series,
        environment=provenance.environment(model_path),
        urdf_sha256=provenance.sha256(urdf),
    )


def _rows(motion: ik.Motion, index: IntArray) -> ik.Motion:
    return ik.Motion(*(getattr(motion, f)[index] for f in motion.__dataclass_fields__))


def _simulated(
    path: Path, robot: pinocchio_robot.Robot, package_dirs: tuple[Path, ...]
) -> mujoco_robot.Simulated:
    """The simulated model: a URDF without the meshes MuJoCo cannot decode (as
    `crosscheck` compiles it), an MJCF as written; motors and the frame's site added."""
    text = None
    if model_format(path) == "urdf":
        stripped = meshes.without_unreadable_meshes(path)
        raw = path.read_text("utf-8") if stripped is None else stripped[0]
        text = mujoco_model.resolve_packages(raw, (*package_dirs, *erd.package_dirs()))
    return mujoco_robot.load(
        path, text=text, parent_joint=robot.parent_joint, placement=robot.placement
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


def _angles(model: Any, qpos: FloatArray) -> FloatArray:
    """The frame's rotation away from its start orientation [rad], per state."""
    _, rotation = mujoco_robot.frames(model, qpos)
    start = rotation[0]
    return np.array(
        [
            np.linalg.norm(pinocchio_robot.log3(start @ r.T)) if np.all(np.isfinite(r)) else np.nan
            for r in rotation
        ]
    )
