"""Two results files of one command, compared: the verdicts that changed, the numbers that
moved beyond their own round-off bound (:mod:`validate.compare.bounds`), and the versions,
settings and model hashes of each side.

Nothing here runs an engine: it reads the two JSON documents only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any, TypeVar

from validate.checks.check import Tolerance
from validate.checks.tolerances_compare import COUNT_UNITS, TOLERANCE_SHARE_MOVE
from validate.compare import bounds
from validate.compare.files import COMPARISON, Side, refuse_incomparable
from validate.results import Command, to_json

# A row's status: the same; a number moved beyond its bound; a verdict (or another
# finding that is not a number) changed; present on one side only.
SAME, MOVED, CHANGED, MISSING = "same", "moved", "changed", "missing"

T = TypeVar("T")

VERSIONS = ("validate", "python", "numpy", "mujoco", "pinocchio", "platform", "model_sha256")


@dataclass(frozen=True)
class Row:
    """One thing compared.

    Attributes:
        section: "verdict", "check", "number" or "robot".
        name: The check's name, the number's JSON path, or "robot: field".
        a, b: Each side's value (None: null, or absent with status "missing").
        unit: The unit of a, b, move and bound ("" for a verdict or a finding).
        move: |a - b| for numbers (inf when one is null), else None.
        bound: The largest move that is round-off, else None.
        status: SAME, MOVED, CHANGED (for a check: its verdict) or MISSING.
        reason: Why the bound has its size, or what changed.
        passed_a, passed_b: A check's verdict on each side (None for other rows).
    """

    section: str
    name: str
    a: Any
    b: Any
    unit: str
    move: float | None
    bound: float | None
    status: str
    reason: str
    passed_a: bool | None = None
    passed_b: bool | None = None


@dataclass(frozen=True)
class Comparison:
    """What `python -m validate compare` found; `same` when no row differs."""

    a: str
    b: str
    command: str
    subject: str
    versions: tuple[tuple[str, Any, Any], ...]
    settings: tuple[tuple[str, Any, Any], ...]
    rows: tuple[Row, ...]

    @property
    def same(self) -> bool:
        return all(r.status == SAME for r in self.rows)

    def differences(self) -> list[Row]:
        return [r for r in self.rows if r.status != SAME]

    def json_fields(self) -> dict[str, Any]:
        return {"command": COMPARISON, "same": self.same, "a": self.a, "b": self.b,
                "compared": self.command, "subject": self.subject,
                "versions": [{"key": k, "a": a, "b": b} for k, a, b in self.versions],
                "settings": [{"key": k, "a": a, "b": b} for k, a, b in self.settings],
                "differences": self.differences(), "rows": self.rows}  # fmt: skip

    def to_json(self) -> str:
        return to_json(self)


def compare(a: Side, b: Side) -> Comparison:
    """Compares two results files of the same command and subject.

    Raises:
        ValidateError: when they are not comparable (files.refuse_incomparable).
    """
    refuse_incomparable(a, b)
    rows = [_categorical("verdict", "passed", a.doc["passed"], b.doc["passed"])]
    rows += _checks(a, b)
    if a.command is Command.CROSSCHECK:
        rows.append(_categorical("verdict", "explained_by", a.doc["explained_by"],
                                 b.doc["explained_by"]))  # fmt: skip
    if a.command is Command.CROSSCHECK_SWEEP:
        rows += _robots(a.doc["rows"], b.doc["rows"])
    else:
        rows += _numbers(bounds.numbers(a.doc, a.command), bounds.numbers(b.doc, b.command))
    return Comparison(str(a.path), str(b.path), str(a.command), a.subject,
                      _versions(a.doc, b.doc), _settings(a.doc, b.doc), tuple(rows))  # fmt: skip


def _categorical(section: str, name: str, a: Any, b: Any) -> Row:
    status = SAME if a == b else CHANGED
    return Row(section, name, a, b, "", None, None, status, "" if a == b else "not a number")


def _keyed(items: Iterable[dict[str, Any]], key: str) -> dict[str, dict[str, Any]]:
    """Items by `key`, a repeated one as "name #2" (so none is lost)."""
    found: dict[str, dict[str, Any]] = {}
    for item in items:
        name, k = str(item[key]), 2
        while name in found:
            name, k = f"{item[key]} #{k}", k + 1
        found[name] = item
    return found


def _union(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    return [*a, *(k for k in b if k not in a)]


def _pairs(
    section: str, a: dict[str, T], b: dict[str, T], rows: list[Row]
) -> Iterator[tuple[str, T, T]]:
    """The items of both sides by name, A's order first; one side's alone are appended to
    `rows` as MISSING."""
    for name in _union(a, b):
        x, y = a.get(name), b.get(name)
        if x is None or y is None:
            rows.append(_missing(section, name, x, y))
        else:
            yield name, x, y


def _checks(a: Side, b: Side) -> list[Row]:
    """Per check by name: its verdict, then its value and tolerance against the larger of
    the two files' bounds for it."""
    ca, cb = _keyed(a.doc["checks"], "name"), _keyed(b.doc["checks"], "name")
    bounds_a, bounds_b = (_check_bounds(s) for s in (a, b))
    rows: list[Row] = []
    for name, x, y in _pairs("check", ca, cb, rows):
        bound = max(bounds_a(x), bounds_b(y), key=lambda t: t.value)
        row = _number("check", name, x["value"], y["value"], x["unit"], bound)
        verdicts = {"passed_a": x["passed"], "passed_b": y["passed"]}
        if x["passed"] != y["passed"]:
            row = dataclasses.replace(row, status=CHANGED, **verdicts)
        rows.append(dataclasses.replace(row, **verdicts))
        tolerance = _number("check", f"{name} (tolerance)", x["tolerance"], y["tolerance"],
                            x["unit"], bound)  # fmt: skip
        if tolerance.status != SAME:  # a tolerance of the scale's size that moved with it
            rows.append(tolerance)
    return rows


def _check_bounds(side: Side) -> Any:
    """The bound of a check of `side`: by its name, its unit, or a share of its tolerance."""
    by_unit = bounds.unit_bounds(side.doc, side.command)
    by_name = bounds.check_bounds(side.doc, side.command)

    def bound(check: dict[str, Any]) -> Tolerance:
        if check["unit"] in COUNT_UNITS:
            return Tolerance(0.0, check["unit"], "a count: any move is a change")
        if check["name"] in by_name:
            return by_name[check["name"]]
        if check["unit"] in by_unit:
            return by_unit[check["unit"]]
        share = TOLERANCE_SHARE_MOVE
        return Tolerance(share.value * (check["tolerance"] or 0.0), check["unit"], share.reason)

    return bound


def _number(section: str, name: str, a: Any, b: Any, unit: str, bound: Tolerance) -> Row:
    fa, fb = (math.nan if v is None else float(v) for v in (a, b))
    if math.isnan(fa) and math.isnan(fb):
        move = 0.0
    elif math.isnan(fa) or math.isnan(fb):
        move = math.inf
    else:
        move = abs(fa - fb)
    status = MOVED if move > bound.value else SAME
    return Row(section, name, a, b, unit, move, bound.value, status, bound.reason)


def _missing(section: str, name: str, a: Any, b: Any) -> Row:
    which = "B" if a is not None else "A"
    return Row(section, name, a is not None, b is not None, "", None, None, MISSING,
               f"not in {which}")  # fmt: skip


def _numbers(a: list[bounds.Number], b: list[bounds.Number]) -> list[Row]:
    na, nb = {n.name: n for n in a}, {n.name: n for n in b}
    rows: list[Row] = []
    for name, x, y in _pairs("number", na, nb, rows):
        bound = max(x.bound, y.bound, key=lambda t: t.value)
        rows.append(_number("number", name, x.value, y.value, bound.unit, bound))
    return rows


def _robots(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> list[Row]:
    """A sweep's rows by robot: a robot on one side only is a difference."""
    ra, rb = _keyed(a, "robot"), _keyed(b, "robot")
    rows: list[Row] = []
    for robot, x, y in _pairs("robot", ra, rb, rows):
        for field in ("verdict", "dof", "explained_by"):
            rows.append(_categorical("robot", f"{robot}: {field}", x[field], y[field]))
        pairs = zip(bounds.row_numbers(x), bounds.row_numbers(y), strict=True)
        for nx, ny in pairs:
            bound = max(nx.bound, ny.bound, key=lambda t: t.value)
            rows.append(_number("robot", f"{robot}: {nx.name}", nx.value, ny.value, "N*m", bound))
    return rows


def _versions(a: dict[str, Any], b: dict[str, Any]) -> tuple[tuple[str, Any, Any], ...]:
    """The environment's versions and hash side by side, and the engine's in settings."""
    ea, eb = a.get("environment", {}), b.get("environment", {})
    found = [(k, ea.get(k), eb.get(k)) for k in VERSIONS]
    for key in ("engine", "engine_version"):
        sa, sb = (d.get("settings", {}).get(key) for d in (a, b))
        if sa is not None or sb is not None:
            found.append((f"settings.{key}", sa, sb))
    if "engines" in a or "engines" in b:
        for k, (x, y) in enumerate(zip(a.get("engines", []), b.get("engines", []), strict=False)):
            found.append((f"engines[{k}]", _engine(x), _engine(y)))
    return tuple(found)


def _engine(e: dict[str, Any]) -> str:
    return f"{e.get('engine')} {e.get('version')} {e.get('precision')} {e.get('device')}"


def _settings(a: dict[str, Any], b: dict[str, Any]) -> tuple[tuple[str, Any, Any], ...]:
    """The settings that differ (the states, tolerances and options of a cross-check;
    a run's dt, integrator, elbow, ...): the evidence is then of another run."""
    keys = ("n_states", "seed", "qd_max", "qdd_max", "atol", "rtol", "allow", "model_format")
    sa = {**a.get("settings", {}), **{k: a[k] for k in keys if k in a}}
    sb = {**b.get("settings", {}), **{k: b[k] for k in keys if k in b}}
    skip = {"engine", "engine_version", "title"}
    return tuple((k, sa.get(k), sb.get(k)) for k in _union(sa, sb)
                 if k not in skip and sa.get(k) != sb.get(k))  # fmt: skip
