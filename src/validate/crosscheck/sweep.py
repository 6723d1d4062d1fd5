"""Every robot of example-robot-data, one line each: a verdict, or why there is none.

`crosscheck --erd all` cross-checks each URDF (one file per robot: a name that only
qualifies a duplicate stem is the same file) and summarizes: robot, degrees of freedom,
verdict, the largest gap as loaded, what explains it, what remains, where a rigid-body
gap is, and the time. A robot the cross-check cannot take gets its one-line reason
(the refusal's message) instead of a verdict.
"""

from __future__ import annotations

import hashlib
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from validate.crosscheck import erd
from validate.crosscheck.inverse import run
from validate.errors import ValidateError
from validate.progress import Progress, none
from validate.provenance import Environment, environment
from validate.results import Command, to_json

MODEL_SUFFIXES = (".xml", ".urdf", ".mjcf")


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
        cautions: Its cross-check's cautions (self-collision, huge contact forces).
        bound: The bound its rigid-body gap was judged by [N*m] (nan when refused).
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
    cautions: tuple[str, ...] = ()
    bound: float = float("nan")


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
    source: str = "example-robot-data"

    @property
    def passed(self) -> bool:
        return all(r.verdict != "FAIL" for r in self.rows)

    def json_fields(self) -> dict[str, Any]:
        # "checks" marks the file as validate results (outputs.refuse_foreign_results);
        # each robot's checks are its own cross-check's.
        return {"command": Command.CROSSCHECK_SWEEP, "source": self.source,
                "n_states": self.n_states, "seed": self.seed, "passed": self.passed,
                "rows": self.rows, "checks": [],
                "environment": self.environment}  # fmt: skip

    def to_json(self) -> str:
        return to_json(self)


def robots() -> dict[str, Path]:
    """One name per URDF file: the shortest name of each."""
    found: dict[Path, str] = {}
    for name, path in sorted(erd.models().items(), key=lambda item: (len(item[0]), item[0])):
        found.setdefault(path, name)
    return {name: path for path, name in sorted(found.items(), key=lambda item: item[1])}


def model_files(paths: list[Path]) -> tuple[Path, dict[str, Path]]:
    """(the folder rows are named from, name -> file) for files and folders given.

    A folder is searched recursively for *.xml, *.urdf and *.mjcf (an included asset
    file is refused on its row, not skipped); a file is taken as it is. Names are the
    paths relative to the folder given, or to the folder holding the files given.

    Raises:
        ValidateError: a path that does not exist, or no model file in them.
    """
    found: dict[Path, None] = {}
    for path in paths:
        if path.is_dir():
            found.update(dict.fromkeys(_inside(path)))
        elif path.is_file():
            found[path] = None
        else:
            raise ValidateError(f"{path} does not exist; give model files or folders of them")
    if not found:
        raise ValidateError(f"no *.xml, *.urdf or *.mjcf file in {', '.join(map(str, paths))}")
    if len(paths) == 1 and paths[0].is_dir():
        root = paths[0]
    else:
        root = Path(os.path.commonpath([p.absolute().parent for p in found]))
    return root, {os.path.relpath(p.absolute(), root.absolute()): p for p in found}


def _inside(folder: Path) -> list[Path]:
    """The model files under `folder`, sorted, symlinked folders followed: each folder
    once (by its real path), so a link to a folder above it or seen before is a cycle
    cut, not a loop."""
    seen: set[str] = set()
    found = []
    for top, dirs, files in os.walk(folder, followlinks=True):
        real = os.path.realpath(top)
        if real in seen:
            dirs[:] = []
            continue
        seen.add(real)
        dirs[:] = sorted(d for d in dirs if os.path.realpath(os.path.join(top, d)) not in seen)
        inside = (Path(top, f) for f in files if Path(f).suffix.lower() in MODEL_SUFFIXES)
        found += [p for p in inside if p.is_file()]
    return sorted(found)


def sweep(
    names: list[str] | None = None,
    *,
    models: dict[str, Path] | None = None,
    root: Path | None = None,
    jobs: int = 1,
    progress: Progress = none,
    **options: Any,
) -> Sweep:
    """Cross-checks the robots named (all by default) with the options of :func:`run`.

    Args:
        names: example-robot-data names; None for every robot (without `models`).
        models: name -> file instead (`model_files`), named from the folder `root`.
        jobs: Processes cross-checking models at once; the rows are the same for any.
        progress: Told each model as it starts (one process) or finishes (several).
    """
    if models is None:
        every = robots()
        chosen = every if names is None else {name: erd.find(name) for name in names}
        folder, source = erd.robots_dir(), "example-robot-data"
    else:
        chosen, folder = models, root if root is not None else Path.cwd()
        source = str(folder)
    tasks = [(name, path, options) for name, path in chosen.items()]
    if jobs > 1 and len(tasks) > 1:
        # spawn: Pinocchio's OpenMP threads do not survive a fork.
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            rows = []
            for k, row in enumerate(pool.map(_row, tasks)):
                progress(row.robot, k, len(tasks))
                rows.append(row)
    else:
        rows = []
        for k, task in enumerate(tasks):
            progress(task[0], k, len(tasks))
            rows.append(_row(task))
    first = next(iter(chosen.values()))
    digest = hashlib.sha256("\n".join(r.sha256 for r in rows).encode()).hexdigest()
    env = replace(environment(first), model_path=str(folder), model_sha256=digest)
    return Sweep(n_states=options.get("n", 1000), seed=options.get("seed", 0), rows=tuple(rows),
                 environment=env, source=source)  # fmt: skip


def _row(task: tuple[str, Path, dict[str, Any]]) -> Row:
    """One model's row: its cross-check's verdict, or why it is refused."""
    name, path, options = task
    started = time.perf_counter()
    try:
        r = run(path, **options)
    except ValidateError as exc:
        return Row(name, str(path), "REFUSED", 0, float("nan"), (), float("nan"), "",
                   str(exc), time.perf_counter() - started, _sha256(path))  # fmt: skip
    # Where the rigid-body gap is: the first body difference, and what Pinocchio dropped.
    where = [r.differences[0].short()] if r.differences else []
    if r.dropped is not None and r.dropped.joints:
        where.append(r.dropped.line())
    return Row(
        robot=name, path=str(path), verdict="PASS" if r.passed else "FAIL",
        dof=r.dofs, largest_gap=r.plain.max, explained_by=r.explained_by,
        remaining=r.remaining.max,
        where="; ".join(where), reason="",
        seconds=time.perf_counter() - started, sha256=r.environment.model_sha256,
        cautions=r.cautions.lines, bound=r.bound,
    )  # fmt: skip


def _sha256(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return ""


def text(s: Sweep, *, failing_only: bool = False) -> str:
    """The sweep as terminal lines: one per robot (`failing_only`: per failing robot, for
    `--summary`), then the counts."""
    lines = [f"{s.source}: {len(s.rows)} robots, {s.n_states} states each, seed {s.seed}"]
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
        if r.cautions:
            why += f"; {len(r.cautions)} caution{'s' if len(r.cautions) > 1 else ''}: "
            why += "; ".join(c.removeprefix("caution: ").split(":")[0] for c in r.cautions)
        lines.append(f"  {r.robot:<{width}}  {r.dof:>3}  {r.verdict:<8}  {r.largest_gap:>10.3g}  "
                     f"{r.remaining:>10.3g}  {r.seconds:>8.2f}  {why}")  # fmt: skip
    counts = {v: sum(r.verdict == v for r in s.rows) for v in ("PASS", "FAIL", "REFUSED")}
    lines += ["", ", ".join(f"{k}: {v}" for k, v in counts.items())]
    return "\n".join(lines)
