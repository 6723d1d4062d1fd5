"""Every robot of example-robot-data, one line each: a verdict, or why there is none.

`crosscheck --erd all` cross-checks each URDF (one file per robot: a name that only
qualifies a duplicate stem is the same file) and summarizes: robot, degrees of freedom,
verdict, the largest gap as loaded, what explains it, what remains, where a rigid-body
gap is, and the time. A robot the cross-check cannot take gets its one-line reason
(the refusal's message) instead of a verdict.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from validate.crosscheck import erd
from validate.crosscheck.inverse import run
from validate.errors import ValidateError
from validate.progress import Progress, none
from validate.provenance import Environment, environment
from validate.results import Command, to_json


@dataclass(frozen=True)
class Row:
    """One robot of the sweep.

    Attributes:
        robot: Its name (the URDF's stem, or package/stem).
        path: The URDF.
        verdict: "PASS", "FAIL" or "REFUSED".
        dof: Degrees of freedom (0 when refused).
        largest_gap: The largest gap as loaded [N*m] (nan when refused).
        explained_by: The effects the gap is made of.
        remaining: The rigid-body gap left [N*m] (nan when refused).
        where: The first body difference, or "".
        reason: Why the cross-check refused the robot, or "".
        seconds: Wall time of its cross-check [s].
        sha256: The URDF's hash.
    """

    robot: str
    path: str
    verdict: str
    dof: int
    largest_gap: float
    explained_by: tuple[str, ...]
    remaining: float
    where: str
    reason: str
    seconds: float
    sha256: str


@dataclass(frozen=True)
class Sweep:
    """The sweep's rows and its settings; `passed` when no robot's check failed.

    `environment` names the robots folder as its model, with the sha256 of the rows'
    sha256 values, one a line in the rows' order.
    """

    n_states: int
    seed: int
    rows: tuple[Row, ...]
    environment: Environment

    @property
    def passed(self) -> bool:
        return all(r.verdict != "FAIL" for r in self.rows)

    def json_fields(self) -> dict[str, Any]:
        # "checks" marks the file as validate results (outputs.refuse_foreign_results);
        # each robot's checks are its own cross-check's.
        return {"command": Command.CROSSCHECK_SWEEP, "n_states": self.n_states,
                "seed": self.seed, "passed": self.passed, "rows": self.rows, "checks": [],
                "environment": self.environment}  # fmt: skip

    def to_json(self) -> str:
        return to_json(self)


def robots() -> dict[str, Path]:
    """One name per URDF file: the shortest name of each."""
    found: dict[Path, str] = {}
    for name, path in sorted(erd.models().items(), key=lambda item: (len(item[0]), item[0])):
        found.setdefault(path, name)
    return {name: path for path, name in sorted(found.items(), key=lambda item: item[1])}


def sweep(names: list[str] | None = None, *, progress: Progress = none, **options: Any) -> Sweep:
    """Cross-checks the robots named (all by default) with the options of :func:`run`;
    `progress` is told each robot as it starts."""
    every = robots()
    chosen = every if names is None else {name: erd.find(name) for name in names}
    rows = []
    for k, (name, path) in enumerate(chosen.items()):
        progress(name, k, len(chosen))
        started = time.perf_counter()
        try:
            r = run(path, **options)
        except ValidateError as exc:
            rows.append(Row(name, str(path), "REFUSED", 0, float("nan"), (), float("nan"), "",
                            str(exc), time.perf_counter() - started, _sha256(path)))  # fmt: skip
            continue
        rows.append(
            Row(
                robot=name, path=str(path), verdict="PASS" if r.passed else "FAIL",
                dof=len(r.joints), largest_gap=r.plain.max, explained_by=r.explained_by,
                remaining=r.remaining.max,
                where=r.differences[0].short() if r.differences else "", reason="",
                seconds=time.perf_counter() - started, sha256=r.environment.model_sha256,
            )
        )  # fmt: skip
    first = next(iter(chosen.values()))
    digest = hashlib.sha256("\n".join(r.sha256 for r in rows).encode()).hexdigest()
    env = replace(environment(first), model_path=str(erd.robots_dir()), model_sha256=digest)
    return Sweep(n_states=options.get("n", 1000), seed=options.get("seed", 0), rows=tuple(rows),
                 environment=env)  # fmt: skip


def _sha256(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return ""


def text(s: Sweep, *, failing_only: bool = False) -> str:
    """The sweep as terminal lines: one per robot (`failing_only`: per failing robot, for
    `--summary`), then the counts."""
    lines = [f"example-robot-data: {len(s.rows)} robots, {s.n_states} states each, seed {s.seed}"]
    width = max([5, *(len(r.robot) for r in s.rows)])
    lines.append(f"  {'robot':<{width}}  {'dof':>3}  verdict   {'gap [N*m]':>10}  "
                 f"{'remains':>10}  {'time [s]':>8}  explained by / why")  # fmt: skip
    for r in s.rows:
        if failing_only and r.verdict != "FAIL":
            continue
        if r.verdict == "REFUSED":
            lines.append(f"  {r.robot:<{width}}  {'-':>3}  REFUSED   {'':>10}  {'':>10}  "
                         f"{r.seconds:>8.2f}  {r.reason}")  # fmt: skip
            continue
        why = ", ".join(r.explained_by) or "-"
        if r.where:
            why += f"; {r.where}"
        lines.append(f"  {r.robot:<{width}}  {r.dof:>3}  {r.verdict:<8}  {r.largest_gap:>10.3g}  "
                     f"{r.remaining:>10.3g}  {r.seconds:>8.2f}  {why}")  # fmt: skip
    counts = {v: sum(r.verdict == v for r in s.rows) for v in ("PASS", "FAIL", "REFUSED")}
    lines += ["", ", ".join(f"{k}: {v}" for k, v in counts.items())]
    return "\n".join(lines)
