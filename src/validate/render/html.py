"""The HTML pages: jinja2 templates, autoescaped, filled from the results and the figures.

One template family: `base.html.j2` (the head with the generator marker and the one
stylesheet, `style.css`; the header; the provenance footer), extended by `report.html.j2`
(a run), `crosscheck.html.j2` and the others (drawn by `crosscheck_page`,
`crosscheck_sweep`, `track_page`), with the pieces they share in `macros.html.j2`. Each
page is self-contained (inline SVG figures, inline style, MathML equations, no script)
and reads only the results; no physics is computed here."""

from __future__ import annotations

import os
import shlex
from collections.abc import Sequence
from datetime import datetime
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import quote

import jinja2
from markupsafe import Markup

from validate import provenance
from validate.checks.check import Check
from validate.outputs import PAGE_MARKER
from validate.render import engines_figures, run_figures, study_figures
from validate.render.mathml import equation
from validate.render.table import TABLE_COLUMNS
from validate.render.typeset import MINUS as _MINUS
from validate.render.typeset import number, over, pair, typeset, typeset_plain, unit
from validate.results import Results, StudyResults

if TYPE_CHECKING:
    from validate.sidebyside import SideBySide


def rerun_command(command: str, options: str) -> str:
    """`command` with `options` ("--integrator rk4") in place of its own values for them."""
    words, wanted = shlex.split(command), shlex.split(options)
    names = {w for w in wanted if w.startswith("--")}
    kept: list[str] = []
    skip = False
    for w in words:
        if skip:
            skip = False
        elif w in names:
            skip = True
        elif w.split("=")[0] not in names:
            kept.append(w)
    return shlex.join([*kept, *wanted])


def advice(checks: Any, command: str) -> dict[str, Any]:
    """What the FAIL banner says to do, from the failing checks' own `cause` and `rerun`:
    each likely cause with the rows it explains, and the one command to rerun (the first
    failing check's that has one), with the rows it is for."""
    causes: dict[str, list[tuple[int, str]]] = {}
    options = ""
    for k, c in enumerate(checks, start=1):
        if c.passed:
            continue
        if c.cause:
            causes.setdefault(c.cause, []).append((k, c.name))
        options = options or c.rerun
    return {
        "causes": list(causes.items()),
        "rerun": rerun_command(command, options) if options and command else "",
        "options": options,
    }


def fixed(x: float, decimals: int) -> str:
    """A table entry with fixed decimals and a true minus sign; -0.000 is shown as 0.000."""
    text = f"{x:.{decimals}f}"
    if text.startswith("-") and float(text) == 0:
        return text[1:]
    return text.replace("-", _MINUS)


@cache
def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("validate.render", "templates"),
        # Always on: model paths, titles and details come from the user's files.
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters.update(
        number=number,
        fixed=fixed,
        unit=unit,
        equation=equation,
        over=over,
        typeset=typeset,
        typeset_plain=typeset_plain,
    )
    env.globals.update(pair=pair)
    # Read as text, not as a template: the stylesheet's braces are CSS, not jinja.
    css, _, _ = env.loader.get_source(env, "style.css")  # type: ignore[union-attr]
    env.globals.update(
        page_marker=Markup(PAGE_MARKER),
        stylesheet=Markup(css.strip()),
        latex2mathml=metadata.version("latex2mathml"),
    )
    return env


def libraries(
    env: provenance.Environment,
    *,
    pinocchio: bool = True,
    mathml: bool = False,
    engine: tuple[str, str] | None = None,
) -> str:
    """The libraries a page's numbers and drawing came from, with their versions: numpy,
    MuJoCo (and `engine`, another engine's name and version), Pinocchio where the command
    ran it, jinja2, and latex2mathml where the page typesets equations. Its figures are
    drawn by render/svgplot, so no plotting library is among them."""
    used = [("numpy", env.numpy), ("mujoco", env.mujoco)]
    used += [engine] if engine else []
    used += [("pinocchio", env.pinocchio)] if pinocchio else []
    used.append(("jinja2", metadata.version("jinja2")))
    used += [("latex2mathml", metadata.version("latex2mathml"))] if mathml else []
    return ", ".join(f"{name} {version}" for name, version in used)


def stylesheet() -> str:
    """The one stylesheet every page inlines."""
    return str(_environment().globals["stylesheet"])


def checks_page(
    template: str,
    result: Any,
    path: Path,
    *,
    json_path: Path | None,
    command: str,
    date: datetime,
    libraries: str,
    dated: bool = True,
    **context: Any,
) -> str:
    """A page whose verdict is its checks' (a run, a study, the engines, a cross-check, a
    track): `template` rendered with what each of them shows, the verdict word, the failing
    rows with their advice for the banner, the environment and the libraries used, the
    provenance and the link to the JSON, and the page's own `context`.

    Args:
        result: What the page shows: its `checks`, `passed` and `environment`.
        path: Where the HTML will be written (the JSON link is relative to it).
        json_path: The JSON results to link to, or None.
        command, date: For provenance (an aware datetime); `dated`: whether it is shown.
    """
    return (
        _environment()
        .get_template(template)
        .render(
            verdict_word="PASS" if result.passed else "FAIL",
            dated=dated,
            failed=failed_rows(result.checks),
            advice=advice(result.checks, command),
            environment=result.environment,
            libraries=libraries,
            provenance=provenance.collect(command=command, date=date),
            json_href=json_link(path, json_path) if json_path is not None else None,
            **context,
        )
    )


def run_page(
    results: Results, page: Path, *, command: str, date: datetime, json_path: Path | None
) -> str:
    """The report page of a run, as HTML for writing at `page`.

    Args:
        results: The run to show; a failing run gets its page too, marked FAIL.
        page: Where the HTML will be written (the JSON link is relative to it).
        command: The command line of the run, for provenance.
        date: When the run was made (aware datetime).
        json_path: The JSON results to link to, or None.
    """
    return checks_page(
        "report.html.j2", results, page, json_path=json_path, command=command, date=date,
        libraries=libraries(results.environment, mathml=bool(results.equations)),
        results=results,
        settings=results.settings,
        checks=results.checks,
        tracking=results.tracking,
        model_name=Path(results.environment.model_path).name,
        figures=run_figures.figures(results),
        columns=TABLE_COLUMNS,
        table=results.table,
    )  # fmt: skip


def convergence_page(
    results: StudyResults, page: Path, *, json_path: Path | None, command: str, date: datetime
) -> str:
    """The page of `python -m validate convergence`, as HTML for writing at `page`: the
    verdict, the error-vs-dt figure with its reference slopes, the checks, provenance.

    Args:
        results: The study to show; a failing one gets its page too, marked FAIL.
        page: Where the HTML will be written (the JSON link is relative to it).
        json_path: The JSON results to link to, or None.
        command: The command line, for provenance. date: When it ran (aware datetime).
    """
    return checks_page(
        "convergence.html.j2", results, page, json_path=json_path, command=command,
        date=date,
        libraries=libraries(results.environment, pinocchio=False, engine=_warp(results)),
        r=results,
        study=results.study,
        study_figure=study_figures.study_figure(results.study, results.checks, None),
    )  # fmt: skip


def _warp(results: StudyResults) -> tuple[str, str] | None:
    """The engine the study ran on besides MuJoCo C (MuJoCo Warp), and its version."""
    engine = results.engine
    if not engine:
        return None
    name = engine.get("engine", "?")
    return ("MuJoCo Warp" if name == "warp" else name), engine.get("engine_version", "?")


def failed_rows(checks: Sequence[Check]) -> list[tuple[int, str]]:
    """(row number from 1, name) of each failing check: the banner links to each row."""
    return [(k, c.name) for k, c in enumerate(checks, start=1) if not c.passed]


def json_link(page: Path, json_path: Path) -> str:
    """Relative URL from the page to the JSON file."""
    relative = os.path.relpath(json_path.resolve(), page.resolve().parent)
    return quote(Path(relative).as_posix())


def engines_page(
    r: SideBySide, page: Path, *, json_path: Path | None, command: str, date: datetime
) -> str:
    """The page of `python -m validate engines`, as HTML for writing at `page`.

    Args:
        r: The side by side to show; a failing one gets its page too, marked FAIL.
        page: Where the HTML will be written (the JSON link is relative to it).
        json_path: The JSON results to link to, or None.
        command: The command line, for provenance. date: When it ran (aware datetime).
    """
    return checks_page(
        "engines.html.j2", r, page, json_path=json_path, command=command, date=date,
        libraries=libraries(
            r.environment, pinocchio=False, engine=("MuJoCo Warp", r.engines[1].version)
        ),
        r=r,
        model_name=Path(r.environment.model_path).name,
        figures=engines_figures.figures(r),
    )  # fmt: skip


environment = _environment  # the one jinja environment, for the other page modules
