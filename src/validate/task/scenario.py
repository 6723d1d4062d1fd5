"""Scenarios: what to check, as data (a small TOML file), loaded and validated.

A scenario declares the arm the model must encode, the straight-line task for the
end effector, its motion profile, and the simulation settings. Everything it holds
is checked here, so later stages can assume finite, positive, consistent numbers.

Profiles and their parameters (table [profile]):

* ``kind = "bang-bang"``: the book's +a then -a; ``acceleration`` [m/s^2] is optional and,
  when given, must be the a = 4 L / T^2 that covers the path.
* ``kind = "trapezoid"``: ``accel_time`` [s] (0 < t_a < T/2) is required; an optional
  ``acceleration`` must be L / (t_a (T - t_a)).
* ``kind = "quintic"``: minimum jerk; no parameters.

An optional table [checks] may declare ``tracking_tolerance`` [m]: the largest distance
of the simulated end effector from the commanded point that the user accepts at the
scenario's dt. Without it the harness accepts 1e-6 m per metre of path
(:data:`validate.checks.tolerances.TRACKING_PER_METRE`).

Whether the arm can follow the task (reach, singularities, the book's |theta2| <= 90 deg)
is judged by :mod:`validate.task.feasibility`, which needs the kinematics.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from validate.arm.params import Arm
from validate.errors import ValidateError
from validate.task import plan
from validate.task.path import Profile, StraightLinePath

INTEGRATORS = ("euler", "implicitfast", "rk4")
ELBOWS = ("pos", "neg")
PROFILES = ("bang-bang", "trapezoid", "quintic")
# Keys each profile kind accepts in [profile]; anything else is refused by name.
PROFILE_KEYS = {
    "bang-bang": ("kind", "acceleration"),
    "trapezoid": ("kind", "accel_time", "acceleration"),
    "quintic": ("kind",),
}
# Scenario names become file names: keep them to one safe path component.
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")

# A declared acceleration must be the one that brings the end effector from start to end
# (bang-bang: a (T/2)^2 == |B - A|). Both sides are decimal literals (4.0 * 0.25 vs 1.0
# here), so only round-off separates them; 1e-9 relative refuses any real inconsistency.
PROFILE_CONSISTENCY_RTOL = 1e-9


@dataclass(frozen=True)
class Scenario:
    """A straight-line task for the end effector and how to simulate it.

    Attributes:
        name: Short identifier, used for output file names.
        title: One line for people.
        arm: The arm the model must encode.
        start: End-effector position at t = 0 in [m], shape (2,).
        end: End-effector position at t = duration in [m], shape (2,).
        duration: Time of the move in [s].
        profile: Motion profile along the line; one of PROFILES.
        accel_time: Ramp time of the trapezoid in [s]; None for the other profiles.
        dt: Simulation timestep in [s].
        integrator: MuJoCo integrator; one of INTEGRATORS.
        elbow: Inverse-kinematics branch: "pos" (theta2 >= 0) or "neg".
        tracking_tolerance: The tracking error in [m] the user accepts ([checks] in the
            TOML); None for the default, 1e-6 m per metre of path.
    """

    name: str
    title: str
    arm: Arm
    start: tuple[float, float]
    end: tuple[float, float]
    duration: float
    profile: str
    accel_time: float | None
    dt: float
    integrator: str
    elbow: str
    tracking_tolerance: float | None = None

    @property
    def length(self) -> float:
        """Length L of the segment from start to end in [m]."""
        return math.dist(self.start, self.end)

    @property
    def acceleration(self) -> float:
        """Peak magnitude of the acceleration along the path in [m/s^2] (the book's 4.0)."""
        return self._profile().peak_acceleration(self.length, self.duration)

    @property
    def switch_times(self) -> tuple[float, ...]:
        """Times in [s] where the acceleration jumps; () for the smooth quintic."""
        return self._profile().switch_times(self.duration)

    @property
    def switch_time(self) -> float | None:
        """The first switch time in [s] (T/2 for bang-bang), or None if there is none."""
        return self.switch_times[0] if self.switch_times else None

    @property
    def path(self) -> StraightLinePath:
        """The straight-line task: from `start` to `end` in `duration` with the profile."""
        return StraightLinePath(
            start=np.array(self.start, dtype=float),
            end=np.array(self.end, dtype=float),
            duration=self.duration,
            profile=self._profile(),
        )

    def _profile(self) -> Profile:
        return Profile(kind=self.profile, accel_time=self.accel_time)

    def with_options(self, **changes: Any) -> Scenario:
        """A copy with some settings replaced (None values are ignored), re-validated."""
        kept = {k: v for k, v in changes.items() if v is not None}
        new = replace(self, **kept)
        _validate(new, source=f"scenario {self.name!r} with {kept}")
        return new


def default_model_path() -> Path:
    """The shipped models/twolink.xml: inside the installed package, or the source tree."""
    packaged = resources.files("validate") / "models" / "twolink.xml"
    if packaged.is_file():
        return Path(str(packaged))
    # An editable install leaves the model at the repository root.
    return Path(__file__).resolve().parents[3] / "models" / "twolink.xml"


def known_scenarios() -> list[str]:
    """Names of the scenarios shipped inside the package."""
    folder = resources.files("validate.task") / "scenarios"
    return sorted(
        p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")
    )


def load_named(name: str) -> Scenario:
    """Loads a shipped scenario by name, e.g. "example3a"."""
    if name not in known_scenarios():
        raise ValidateError(
            f"unknown scenario {name!r}; known scenarios: {', '.join(known_scenarios())}"
        )
    text = (resources.files("validate.task") / "scenarios" / f"{name}.toml").read_text("utf-8")
    return parse(text, source=f"scenario {name!r}")


def load_file(path: str | Path) -> Scenario:
    """Loads a scenario from a TOML file."""
    path = Path(path)
    return parse(read_task_file(path, what="scenario file"), source=str(path))


def read_task_file(path: Path, *, what: str) -> str:
    """The text of a task's TOML file (a scenario, a track task), or one line saying why
    it cannot be read; `what` names the file in it ("scenario file")."""
    try:
        return path.read_text("utf-8")
    except OSError as exc:
        raise ValidateError(f"cannot read {what} {path}: {exc.strerror}; check the path") from None
    except UnicodeDecodeError:
        raise ValidateError(f"{what} {path} is not UTF-8 text; save it as UTF-8") from None


def parse(text: str, *, source: str) -> Scenario:
    """Parses and validates scenario TOML.

    Args:
        text: The TOML document.
        source: Where it came from, for error messages.

    Raises:
        ValidateError: on malformed TOML, missing keys, wrong types or bad values.
    """
    reader = _Reader.of_toml(text, source)
    reader.refuse_unknown(SCHEMA)
    arm = Arm(**{k: reader.number("arm", k) for k in ("l1", "l2", "m1", "m2", "g")})
    kind = reader.choice("profile", "kind", PROFILES)
    reader.only_keys("profile", PROFILE_KEYS[kind], what=f"a {kind} profile")
    scenario = Scenario(
        name=reader.string(None, "name"),
        title=reader.string(None, "title"),
        arm=arm,
        start=reader.point("path", "start"),
        end=reader.point("path", "end"),
        duration=reader.number("path", "duration"),
        profile=kind,
        accel_time=reader.number("profile", "accel_time") if kind == "trapezoid" else None,
        dt=reader.number("simulation", "dt"),
        integrator=reader.choice("simulation", "integrator", INTEGRATORS),
        elbow=reader.choice("simulation", "elbow", ELBOWS),
        tracking_tolerance=(
            reader.number("checks", "tracking_tolerance")
            if reader.has("checks", "tracking_tolerance")
            else None
        ),
    )
    _validate(scenario, source=source)
    if reader.has("profile", "acceleration"):
        _check_declared_acceleration(scenario, reader.number("profile", "acceleration"), source)
    return scenario


def _check_declared_acceleration(s: Scenario, declared: float, source: str) -> None:
    """A declared acceleration must be the profile's own: it is a check, not an input."""
    needed = s.acceleration
    if not math.isclose(declared, needed, rel_tol=PROFILE_CONSISTENCY_RTOL):
        covered = declared / needed * s.length if needed > 0 else math.inf
        raise ValidateError(
            f"{source}: a {s.profile} profile with acceleration {declared} m/s^2 over "
            f"{s.duration} s covers {covered:.6g} m, but the path is {s.length:.6g} m long; "
            # repr: the shortest decimal that parses back to this very float, so the
            # suggested value pasted into the TOML passes the test above.
            f"set profile.acceleration = {needed!r} or remove it"
        )


def _validate(s: Scenario, *, source: str) -> None:
    if not NAME_PATTERN.fullmatch(s.name) or ".." in s.name:
        raise ValidateError(
            f"{source}: name {s.name!r} must be 1-64 letters, digits, '_', '-' or '.', "
            "starting with a letter or digit (it names the output files)"
        )
    positive = {
        "arm.l1": s.arm.l1,
        "arm.l2": s.arm.l2,
        "arm.m1": s.arm.m1,
        "arm.m2": s.arm.m2,
        "arm.g": s.arm.g,
        "path.duration": s.duration,
        "simulation.dt": s.dt,
    }
    if s.tracking_tolerance is not None:
        positive["checks.tracking_tolerance"] = s.tracking_tolerance
    if s.profile == "trapezoid":
        positive["profile.accel_time"] = s.accel_time if s.accel_time is not None else math.nan
    for key, value in positive.items():
        if not math.isfinite(value) or value <= 0:
            raise ValidateError(f"{source}: {key} = {value} must be a positive finite number")
    if s.integrator not in INTEGRATORS:
        raise ValidateError(f"{source}: integrator {s.integrator!r} is not one of {INTEGRATORS}")
    if s.elbow not in ELBOWS:
        raise ValidateError(f"{source}: elbow {s.elbow!r} is not one of {ELBOWS}")
    if s.profile not in PROFILES:
        raise ValidateError(f"{source}: profile {s.profile!r} is not one of {PROFILES}")
    if s.length == 0:
        raise ValidateError(f"{source}: path.start and path.end are the same point {s.start}")
    if not math.isfinite(s.length):
        raise ValidateError(
            f"{source}: path from {s.start} to {s.end} has no finite length; use coordinates "
            "in metres within the arm's reach"
        )
    if s.profile == "trapezoid" and s.accel_time is not None and s.accel_time >= s.duration / 2:
        raise ValidateError(
            f"{source}: profile.accel_time = {s.accel_time} s must be shorter than half the "
            f"duration ({s.duration / 2:g} s) to leave a cruise phase; for no cruise phase use "
            'kind = "bang-bang"'
        )
    first = s.switch_time if s.switch_time is not None else s.duration
    if s.dt > first:
        what = "the switch time" if s.switch_time is not None else "the duration"
        raise ValidateError(
            f"{source}: dt = {s.dt} s is longer than {what} {first} s; use a smaller dt"
        )
    try:
        plan.check_timestep(s.path, s.dt)
    except ValidateError as exc:
        raise ValidateError(f"{source}: {exc}") from None


# The keys of every table but [profile] (whose keys depend on its kind: PROFILE_KEYS).
SCHEMA: dict[str, tuple[str, ...]] = {
    "": ("name", "title", "arm", "path", "profile", "simulation", "checks"),
    "arm": ("l1", "l2", "m1", "m2", "g"),
    "path": ("start", "end", "duration"),
    "simulation": ("dt", "integrator", "elbow"),
    "checks": ("tracking_tolerance",),
}


class _Reader:
    """Typed access to the TOML tables, with errors that name the key."""

    def __init__(self, doc: dict[str, Any], source: str) -> None:
        self.doc = doc
        self.source = source

    @classmethod
    def of_toml(cls, text: str, source: str) -> _Reader:
        """The reader of a TOML document, or one line saying where its syntax is wrong."""
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValidateError(f"{source} is not valid TOML: {exc}; fix the syntax") from None
        return cls(doc, source)

    def _get(self, table: str | None, key: str) -> Any:
        name = key if table is None else f"{table}.{key}"
        where: Any = self.doc if table is None else self.doc.get(table)
        if table is not None and not isinstance(where, dict):
            raise ValidateError(f"{self.source}: missing table [{table}]; add it")
        if key not in where:
            raise ValidateError(f"{self.source}: missing key {name}; add it")
        return where[key]

    def has(self, table: str, key: str) -> bool:
        where = self.doc.get(table)
        return isinstance(where, dict) and key in where

    def refuse_unknown(self, schema: dict[str, tuple[str, ...]]) -> None:
        """A misspelt key is refused, not silently replaced by a default."""
        for table, allowed in schema.items():
            where = self.doc if table == "" else self.doc.get(table)
            if not isinstance(where, dict):
                continue  # a missing table is reported where its first key is read
            extra = sorted(set(where) - set(allowed))
            if extra:
                name = extra[0] if table == "" else f"{table}.{extra[0]}"
                raise ValidateError(
                    f"{self.source}: unknown key {name} (known: {', '.join(allowed)}); "
                    "fix or remove it"
                )

    def only_keys(self, table: str, allowed: tuple[str, ...], *, what: str) -> None:
        self._get(table, allowed[0])  # the table exists
        extra = sorted(set(self.doc[table]) - set(allowed))
        if extra:
            raise ValidateError(
                f"{self.source}: {table}.{extra[0]} is not a parameter of {what} (it takes "
                f"{', '.join(allowed)}); remove it"
            )

    def number(self, table: str | None, key: str) -> float:
        value = self._get(table, key)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValidateError(
                f"{self.source}: {table}.{key} must be a number, got {type(value).__name__} "
                f"{value!r}"
            )
        value = float(value)
        if not math.isfinite(value):
            raise ValidateError(f"{self.source}: {table}.{key} = {value} must be finite")
        return value

    def string(self, table: str | None, key: str) -> str:
        value = self._get(table, key)
        if not isinstance(value, str) or not value.strip():
            raise ValidateError(f"{self.source}: {key} must be a non-empty string, got {value!r}")
        return value

    def choice(self, table: str, key: str, options: tuple[str, ...]) -> str:
        value = self._get(table, key)
        if value not in options:
            raise ValidateError(
                f"{self.source}: {table}.{key} = {value!r} is not one of {', '.join(options)}"
            )
        return str(value)

    def point(self, table: str, key: str) -> tuple[float, float]:
        value = self._get(table, key)
        if (
            not isinstance(value, list)
            or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)
        ):
            raise ValidateError(
                f"{self.source}: {table}.{key} must be a list of two numbers [x, y] in m, "
                f"got {value!r}"
            )
        x, y = float(value[0]), float(value[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValidateError(f"{self.source}: {table}.{key} = {value} must be finite")
        return (x, y)


Reader = _Reader  # the typed TOML access, for the other task files (task/track.py)
