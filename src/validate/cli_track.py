"""`track`'s command line: its options, and the task they make (the rest of the CLI is
:mod:`validate.__main__`)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from validate import app
from validate.errors import ValidateError
from validate.task import track as task_file
from validate.task.path import Profile
from validate.task.scenario import INTEGRATORS, PROFILES


def add(
    commands: argparse._SubParsersAction,
    *,
    positive_float: Callable[[str], float],
    add_output_options: Callable[..., None],
) -> None:
    """Registers `track`; the number type and output options are the CLI's own."""
    cmd = commands.add_parser(
        "track",
        help="Example 3A for a real arm: a frame along a straight line, open loop on RNEA",
        description="Move a robot's frame along a straight line (orientation held) by exact "
        "inverse kinematics, drive MuJoCo open loop with Pinocchio's RNEA torques held at "
        "each step's midpoint, and check: parity of the simulated model with the URDF, the "
        "torques three ways, tracking and its solution verification at dt/2 and dt/4, the "
        "energy balance, warnings and stability. ROBOT is an example-robot-data name, a "
        "URDF, or 'all' (every arm of example-robot-data with its default task).",
    )
    cmd.add_argument(
        "robot", metavar="ROBOT", nargs="?", help="example-robot-data name, URDF path, or all"
    )
    cmd.add_argument(
        "--erd", metavar="NAME", help="an example-robot-data name (or all), as crosscheck's"
    )
    cmd.add_argument(
        "--engine",
        choices=("mujoco", "warp"),
        default="mujoco",
        help="the simulator checked: mujoco (MuJoCo C, float64; default) or warp (MuJoCo "
        "Warp, float32 bounds, needs pip install '.[warp]')",
    )
    cmd.add_argument(
        "--task",
        type=Path,
        metavar="TOML",
        help="a track task file (see docs/track.md); flags override it",
    )
    cmd.add_argument(
        "--model",
        help="the simulated MJCF or URDF, as written (default: MuJoCo's load of the robot's "
        "URDF for a free-space move: its contacts and dry friction off)",
    )
    cmd.add_argument(
        "--frame",
        help="the frame moved (default: the robot's documented one, else its hand's tool: "
        "the link nearest the last joint before the tree branches or ends)",
    )
    cmd.add_argument(
        "--q0",
        type=float,
        nargs="+",
        metavar="Q",
        help="start joint values in the URDF's joint order [rad or m]",
    )
    cmd.add_argument(
        "--move",
        type=float,
        nargs=3,
        metavar=("DX", "DY", "DZ"),
        help="displacement of the frame [m] (default: 15 %% of the reach along +z; a "
        "2-joint arm's in its plane)",
    )
    cmd.add_argument(
        "--duration",
        type=positive_float,
        metavar="SECONDS",
        help="duration of the move (default 1 s)",
    )
    cmd.add_argument(
        "--profile",
        choices=PROFILES,
        help="motion profile (default bang-bang, as Example 3A)",
    )
    cmd.add_argument(
        "--accel-time", type=positive_float, metavar="SECONDS", help="the trapezoid's ramp time"
    )
    cmd.add_argument(
        "--dt",
        type=positive_float,
        metavar="SECONDS",
        help="timestep (default 0.001 s); must divide the duration and switch times",
    )
    cmd.add_argument(
        "--integrator",
        choices=INTEGRATORS,
        help="MuJoCo integrator (default rk4)",
    )
    cmd.add_argument(
        "--tracking-tolerance",
        type=positive_float,
        metavar="METRES",
        help="the tracking error accepted (default 1e-6 m per metre of reach)",
    )
    cmd.add_argument(
        "--active",
        nargs="+",
        metavar="JOINT",
        help="the joints the inverse kinematics moves (the others are locked)",
    )
    cmd.add_argument(
        "--package-dir",
        type=Path,
        action="append",
        default=[],
        metavar="DIR",
        help="a folder holding ROS packages the URDF's package:// paths name",
    )
    add_output_options(cmd, default_json="track-ROBOT.json", report=True)
    cmd.set_defaults(handler=_track)


def _track(args: argparse.Namespace) -> int:
    if args.erd is not None:
        if args.robot is not None:
            raise ValidateError(f"give ROBOT ({args.robot}) or --erd ({args.erd}), not both")
        args.robot = args.erd
    if args.task is None and args.robot is None:
        raise ValidateError("give ROBOT (an example-robot-data name, a URDF, or all) or --task")
    base = (
        task_file.load_file(args.task)
        if args.task is not None
        else task_file.Track(robot=args.robot)
    )
    changes: dict[str, Any] = {}
    for flag in ("robot", "model", "frame", "duration", "dt", "integrator"):
        if getattr(args, flag) is not None:
            changes[flag] = getattr(args, flag)
    if args.tracking_tolerance is not None:
        changes["tracking_tolerance"] = args.tracking_tolerance
    if args.q0 is not None:
        changes["q0"] = tuple(args.q0)
    if args.move is not None:
        changes["move"] = tuple(args.move)
    if args.active is not None:
        changes["active"] = tuple(args.active)
    if args.profile is not None or args.accel_time is not None:
        kind = args.profile or base.profile.kind
        if (args.accel_time is not None) != (kind == "trapezoid"):
            raise ValidateError("--accel-time goes with --profile trapezoid, and only with it")
        changes["profile"] = Profile(kind, args.accel_time)
    task = task_file.check(replace(base, **changes), source="track")
    return app.track(
        task,
        package_dirs=tuple(args.package_dir),
        engine=args.engine,
        out=args.out,
        json_path=args.json,
        report=not args.no_report,
        command=args.command_line,
        summary=args.summary,
    )
