"""`track`'s task: a robot's frame moved along a straight line, as data, validated.

A track task names the robot (an example-robot-data name or a URDF), the simulated model
(None: MuJoCo's own load of the same URDF), the frame to move (None: the chain's tip),
the start configuration (None: the robot's documented start, :data:`STARTS`, or the one
:mod:`validate.robot.start` chooses), the displacement (None: 15 % of the robot's reach
along +z, to one significant digit), the duration and profile (as `run`'s), and the
simulation. From a TOML file (:func:`parse`, keys below) or from the command line; both
are judged by :func:`check`, so either is refused with the same one line.

    robot = "ur5_robot"            # or a URDF path, relative to the TOML's folder
    model = "ur5.xml"              # optional: the simulated MJCF
    frame = "tool0"                # optional
    q0 = [0, -1.2, 1.5, -1.9, -1.57, 0.3]       # optional, the URDF's joint order
    move = [0, 0, 0.2]             # optional [m]
    duration = 1.0                 # [s]
    active = ["shoulder_pan_joint", ...]        # optional: the joints the IK moves
    [profile]  kind = "bang-bang" | "trapezoid" (accel_time) | "quintic"
    [simulation]  dt = 0.001, integrator = "rk4"
    [checks]  tracking_tolerance = 1e-6    # optional [m]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from validate.errors import ValidateError
from validate.task import plan
from validate.task.path import Profile
from validate.task.scenario import INTEGRATORS, PROFILE_KEYS, PROFILES, Reader, read_task_file

# Start configurations chosen away from singularities and limits along the default move
# (measured while planning: sigma_min of the scaled Jacobian >= 0.12 along each line),
# with the frame they move. Other arms get :mod:`validate.robot.start`'s choice.
STARTS: dict[str, tuple[str, tuple[float, ...]]] = {
    "ur5_robot": ("tool0", (0.0, -1.2, 1.5, -1.9, -1.57, 0.3)),
    "ur10_robot": ("tool0", (0.0, -1.2, 1.5, -1.9, -1.57, 0.3)),
    "panda": ("panda_hand", (0.0, -0.5, 0.0, -2.2, 0.0, 1.7, 0.8, 0.02, 0.02)),
    "xarm7": ("link_eef", (0.1, -0.5, 0.2, 0.8, 0.1, 1.0, 0.3)),
}
# The default displacement: this share of the robot's reach, along +z.
MOVE_SHARE = 0.15
DEFAULT_DURATION = 1.0
DEFAULT_DT = 1e-3
BANG_BANG = Profile("bang-bang")  # Example 3A's, the default


@dataclass(frozen=True)
class Track:
    """What `track` runs. Paths are as given (resolved by the app).

    Attributes:
        robot: An example-robot-data name, or a URDF path.
        model: The simulated MJCF or URDF; None: MuJoCo's own load of the robot's URDF.
        frame: The moved frame; None: the tip of the robot's longest chain.
        q0: Start angles in the URDF's joint order [rad] or [m]; None: the default.
        move: Displacement of the frame's origin [m], (dx, dy, dz); None: the default.
        duration: T [s]. profile: s(t), as `run`'s.
        dt: Timestep [s]. integrator: MuJoCo's.
        tracking_tolerance: The error [m] the user accepts; None: 1e-6 m per metre of
            the robot's reach.
        active: The joints the inverse kinematics moves; None: the chain's first ones.
    """

    robot: str
    model: str | None = None
    frame: str | None = None
    q0: tuple[float, ...] | None = None
    move: tuple[float, float, float] | None = None
    duration: float = DEFAULT_DURATION
    profile: Profile = BANG_BANG
    dt: float = DEFAULT_DT
    integrator: str = "rk4"
    tracking_tolerance: float | None = None
    active: tuple[str, ...] | None = None


def check(task: Track, *, source: str) -> Track:
    """Refuses a task whose numbers cannot be run (one line naming the key), else returns it.

    Raises:
        ValidateError: a non-positive or non-finite number, a zero or non-finite move, an
            unknown integrator or profile, or a dt that does not divide the task's times.
    """
    positive = {"duration": task.duration, "dt": task.dt}
    if task.tracking_tolerance is not None:
        positive["tracking_tolerance"] = task.tracking_tolerance
    if task.profile.kind == "trapezoid":
        positive["accel_time"] = task.profile.accel_time or math.nan
    for key, value in positive.items():
        if not (math.isfinite(value) and value > 0):
            raise ValidateError(f"{source}: {key} = {value} must be a positive finite number")
    if task.integrator not in INTEGRATORS:
        raise ValidateError(f"{source}: integrator {task.integrator!r} is not one of {INTEGRATORS}")
    if task.profile.kind not in PROFILES:
        raise ValidateError(f"{source}: profile {task.profile.kind!r} is not one of {PROFILES}")
    if task.move is not None:
        if len(task.move) != 3 or not all(math.isfinite(x) for x in task.move):
            raise ValidateError(f"{source}: move {task.move} must be three finite numbers [m]")
        if not any(task.move):
            raise ValidateError(f"{source}: move is zero: give the frame a displacement [m]")
    if task.q0 is not None and not all(math.isfinite(x) for x in task.q0):
        raise ValidateError(f"{source}: q0 {task.q0} must be finite numbers")
    accel = task.profile.accel_time
    if task.profile.kind == "trapezoid" and accel is not None and accel >= task.duration / 2:
        raise ValidateError(
            f"{source}: accel_time = {accel} s must be shorter than half the duration "
            f"({task.duration / 2:g} s); for no cruise phase use the bang-bang profile"
        )
    try:
        plan.check_timestep(_Times(task), task.dt)
    except ValidateError as exc:
        raise ValidateError(f"{source}: {exc}") from None
    return task


@dataclass(frozen=True)
class _Times:
    """A task's duration and switch times: what the step grid is judged by."""

    task: Track

    @property
    def duration(self) -> float:
        return self.task.duration

    @property
    def switch_times(self) -> tuple[float, ...]:
        return self.task.profile.switch_times(self.task.duration)


SCHEMA: dict[str, tuple[str, ...]] = {
    "": ("robot", "model", "frame", "q0", "move", "duration", "active", "profile",
         "simulation", "checks"),
    "simulation": ("dt", "integrator"),
    "checks": ("tracking_tolerance",),
}  # fmt: skip


def load_file(path: Path) -> Track:
    """A track task from a TOML file; robot and model paths relative to its folder.

    Raises:
        ValidateError: unreadable file, malformed TOML, unknown or mistyped keys, or
            numbers :func:`check` refuses.
    """
    text = read_task_file(path, what="task file")
    return parse(text, source=str(path), folder=path.parent)


def parse(text: str, *, source: str, folder: Path) -> Track:
    """Parses and validates a track task's TOML (see the module's docstring)."""
    reader = Reader.of_toml(text, source)
    doc = reader.doc
    reader.refuse_unknown(SCHEMA)
    robot = reader.string(None, "robot")
    if robot.endswith(".urdf"):
        robot = str(folder / robot)
    kind = reader.choice("profile", "kind", PROFILES) if "profile" in doc else "bang-bang"
    if "profile" in doc:
        reader.only_keys("profile", PROFILE_KEYS[kind], what=f"a {kind} profile")
    profile = Profile(kind, reader.number("profile", "accel_time") if kind == "trapezoid" else None)

    def optional_numbers(key: str, size: int | None) -> tuple[float, ...] | None:
        if key not in doc:
            return None
        value = doc[key]
        ok = isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        )
        if not ok or (size is not None and len(value) != size):
            want = f"{size} numbers" if size else "numbers"
            raise ValidateError(f"{source}: {key} must be a list of {want}, got {value!r}")
        return tuple(float(v) for v in value)

    move = optional_numbers("move", 3)
    active = doc.get("active")
    if active is not None and not (
        isinstance(active, list) and all(isinstance(a, str) for a in active)
    ):
        raise ValidateError(f"{source}: active must be a list of joint names, got {active!r}")
    task = Track(
        robot=robot,
        model=str(folder / reader.string(None, "model")) if "model" in doc else None,
        frame=reader.string(None, "frame") if "frame" in doc else None,
        q0=optional_numbers("q0", None),
        move=None if move is None else (move[0], move[1], move[2]),
        duration=reader.number(None, "duration") if "duration" in doc else DEFAULT_DURATION,
        profile=profile,
        dt=reader.number("simulation", "dt") if reader.has("simulation", "dt") else DEFAULT_DT,
        integrator=(
            reader.choice("simulation", "integrator", INTEGRATORS)
            if reader.has("simulation", "integrator")
            else "rk4"
        ),
        tracking_tolerance=(
            reader.number("checks", "tracking_tolerance")
            if reader.has("checks", "tracking_tolerance")
            else None
        ),
        active=None if active is None else tuple(active),
    )
    return check(task, source=source)
