"""The sweep of `crosscheck --erd all` and `crosscheck PATH...`, for its page and its
terminal text: FAIL rows first, then PASS, then the refusals grouped by their cause; each
row with the command that reproduces it, and (where the rows carry the bound they were
judged by) the bound and how many times it the rigid-body gap is.

Drawn from the sweep alone (:class:`validate.crosscheck.sweep.Sweep`); no physics here.
"""

from __future__ import annotations

import math
import os
import re
import shlex
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from markupsafe import Markup, escape

from validate import provenance
from validate.render.html import environment, json_link, libraries

ERD = "example-robot-data"
_ORDER = {"FAIL": 0, "PASS": 1}
# crosscheck's options that take no value; of the others, those a one-model rerun drops
# (which models, how many processes, where the files go).
_FLAGS = {"--strict", "--summary", "--no-report", "-h", "--help"}
_DROPPED = {"--erd", "--jobs", "--out", "--json", "--summary", "--no-report"}
_COMMAND = ["python", "-m", "validate", "crosscheck"]


@dataclass(frozen=True)
class Refusals:
    """The refused rows that share a cause.

    Attributes:
        cause: What they share, e.g. "does not compile in MuJoCo: inertia must satisfy
            A + B >= C".
        rows: The rows, in the sweep's order.
    """

    cause: str
    rows: tuple[Any, ...]


def bound(row: Any) -> float:
    """The bound the row's rigid-body gap was judged by [N*m], or nan where the row does
    not carry it (a refusal, or a sweep written before rows carried their bound)."""
    value = getattr(row, "bound", math.nan)
    return float(value) if value is not None else math.nan


def ratio(row: Any) -> float:
    """The rigid-body gap left over its bound (above 1: the row fails), or nan."""
    b = bound(row)
    return float(row.remaining) / b if b > 0 and math.isfinite(row.remaining) else math.nan


def judged(s: Any) -> list[Any]:
    """The rows with a verdict: FAIL first, each verdict in the sweep's order."""
    rows = [r for r in s.rows if r.verdict in _ORDER]
    return sorted(rows, key=lambda r: _ORDER[r.verdict])


def cause(row: Any) -> str:
    """A refusal's cause, without its file and without what is particular to the robot
    (the element, the links, the fix): "does not compile in MuJoCo: error 'inertia must
    have positive eigenvalues' in fullinertia", "has no joints"."""
    text = row.reason.replace(row.path, "").removeprefix("model file ").strip()
    _, compiled, message = text.partition("does not compile in MuJoCo: ")
    if compiled:
        return compiled + re.split(r" \(|; |: ", message)[0]
    return re.split(r" \(|; |: ", text)[0]


def refusals(s: Any) -> list[Refusals]:
    """The refused rows grouped by :func:`cause`, the largest group first."""
    groups: dict[str, list[Any]] = {}
    for r in s.rows:
        if r.verdict == "REFUSED":
            groups.setdefault(cause(r), []).append(r)
    ordered = sorted(groups.items(), key=lambda item: -len(item[1]))
    return [Refusals(c, tuple(rows)) for c, rows in ordered]


def reproduce(s: Any, row: Any, command: str) -> str:
    """The command that cross-checks `row`'s model alone with the sweep's options: the
    sweep's own command line without the models, --jobs and the output options."""
    try:
        words = shlex.split(command)
    except ValueError:  # an unbalanced quote: the words as they stand
        words = command.split()
    if "crosscheck" not in words:
        words = _COMMAND
    start = words.index("crosscheck") + 1
    kept, skip = words[:start], False
    for k, w in enumerate(words[start:], start=start):
        if skip:
            skip = False
            continue
        name = w.split("=")[0]
        takes_value = name.startswith("-") and name not in _FLAGS and "=" not in w
        if name in _DROPPED or not name.startswith("-"):
            skip = takes_value
            continue
        kept.append(w)
        if takes_value and k + 1 < len(words):
            kept.append(words[k + 1])
            skip = True
    target = ["--erd", row.robot] if s.source == ERD else [row.path]
    return shlex.join([*kept, *target])


def caution_heads(row: Any) -> str:
    """What each of the row's cautions is about, in a few words: "the robot collides
    with itself in 1000 of 1000 sampled states; contact and constraint forces reach ..."."""
    return "; ".join(c.removeprefix("caution: ").split(":")[0] for c in row.cautions)


def breakable(name: str) -> Markup:
    """A robot's name that may wrap after each underscore or dot (a <wbr>, which a copy
    of the name does not carry), so that a long name does not widen the table."""
    return Markup(str(escape(name)).replace("_", "_<wbr>").replace(".", ".<wbr>"))


def counts(s: Any) -> dict[str, int]:
    return {v: sum(r.verdict == v for r in s.rows) for v in ("PASS", "FAIL", "REFUSED")}


def page(s: Any, path: Path, *, json_path: Path | None, command: str, date: datetime) -> str:
    """The sweep's page (see the module), as HTML for writing at `path`."""
    rows = judged(s)
    # Each row's reason (or body difference) with its file named from the robots
    # folder: the absolute path, repeated on every row, would set the column's width.
    folder = s.environment.model_path

    def shown(r: Any) -> str:
        return str(r.reason or r.where).replace(r.path, os.path.relpath(r.path, folder))

    return (
        environment()
        .get_template("crosscheck_sweep.html.j2")
        .render(
            s=s,
            rows=rows,
            groups=refusals(s),
            counts=counts(s),
            failed=[r for r in rows if r.verdict == "FAIL"],
            shown=shown,
            command_for=lambda r: reproduce(s, r, command),
            caution_heads=caution_heads,
            breakable=breakable,
            bound=bound,
            ratio=ratio,
            bounds=any(math.isfinite(bound(r)) for r in rows),
            seconds=sum(r.seconds for r in s.rows),
            dated=True,
            environment=s.environment,
            libraries=libraries(s.environment),
            provenance=provenance.collect(command=command, date=date),
            json_href=json_link(path, json_path) if json_path is not None else None,
        )
    )


def text(s: Any, *, failing_only: bool = False) -> str:
    """The sweep as terminal lines: the rows with a verdict, FAIL first (`failing_only`:
    the failing ones alone, for `--summary`); then one line per cause of refusal naming
    its robots; then the counts."""
    lines = [f"{s.source}: {len(s.rows)} robots, {s.n_states} states each, seed {s.seed}"]
    rows = [r for r in judged(s) if r.verdict == "FAIL" or not failing_only]
    bounds = any(math.isfinite(bound(r)) for r in rows)
    width = max([5, *(len(r.robot) for r in rows)])
    extra = f"  {'bound':>9}  {'x bound':>7}" if bounds else ""
    lines.append(f"  {'robot':<{width}}  {'dof':>3}  verdict   {'gap [N*m]':>10}  "
                 f"{'remains':>10}{extra}  {'time [s]':>8}  explained by / why")  # fmt: skip
    for r in rows:
        why = ", ".join(r.explained_by) or "-"
        if r.where:
            why += f"; {r.where}"
        if r.cautions:
            why += f"; {len(r.cautions)} caution{'s' if len(r.cautions) > 1 else ''}: "
            why += caution_heads(r)
        extra = f"  {bound(r):>9.3g}  {ratio(r):>7.3g}" if bounds else ""
        lines.append(f"  {r.robot:<{width}}  {r.dof:>3}  {r.verdict:<8}  {r.largest_gap:>10.3g}  "
                     f"{r.remaining:>10.3g}{extra}  {r.seconds:>8.2f}  {why}")  # fmt: skip
    groups = [] if failing_only else refusals(s)
    if groups:
        lines += ["", "refused (each robot's whole reason is on the page and in the JSON):"]
    for g in groups:
        lines.append(f"  {len(g.rows)} {g.cause}: {', '.join(r.robot for r in g.rows)}")
    n = counts(s)
    lines += ["", ", ".join(f"{k}: {v}" for k, v in n.items())]
    return "\n".join(lines)
