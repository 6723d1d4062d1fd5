"""The page: jinja2 template, autoescaped, filled from the Results and the figures."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from urllib.parse import quote

import jinja2
from markupsafe import Markup

from validate.report import plots, provenance
from validate.results import Results

_DEG = 180.0 / math.pi
_MINUS = "\N{MINUS SIGN}"


@dataclass(frozen=True)
class Column:
    """A column of the book-style table: the row's key, a heading, and how to show it."""

    key: str
    symbol: str
    unit: str
    scale: float
    decimals: int


# Degrees for people, as the book prints its tables; SI units elsewhere.
TABLE_COLUMNS = (
    Column("t", "t", "s", 1.0, 2),
    Column("y", "y", "m", 1.0, 4),
    Column("theta1", "θ1", "deg", _DEG, 3),
    Column("theta2", "θ2", "deg", _DEG, 3),
    Column("omega1", "ω1", "deg/s", _DEG, 3),
    Column("omega2", "ω2", "deg/s", _DEG, 3),
    Column("alpha1", "α1", "deg/s²", _DEG, 2),
    Column("alpha2", "α2", "deg/s²", _DEG, 2),
    Column("tau1", "τ1", "N·m", 1.0, 3),
    Column("tau2", "τ2", "N·m", 1.0, 3),
)


def number(x: float, digits: int = 3) -> Markup:
    """A measured value for people: 3 significant digits, powers of ten as superscripts."""
    x = float(x)
    if not math.isfinite(x):
        return Markup("not finite") if math.isnan(x) else Markup("infinite")
    if x.is_integer() and abs(x) < 1e6:
        return Markup(f"{x:.0f}")
    if 1e-3 <= abs(x) < 1e4:
        return Markup(f"{x:.{digits}g}".replace("-", _MINUS))
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".").replace("-", _MINUS)
    power = str(int(exponent)).replace("-", _MINUS)
    return Markup(f"{mantissa}&#8239;×&#8239;10<sup>{power}</sup>")


def fixed(x: float, decimals: int) -> str:
    """A table entry with fixed decimals and a true minus sign; -0.000 is shown as 0.000."""
    text = f"{x:.{decimals}f}"
    if text.startswith("-") and float(text) == 0:
        return text[1:]
    return text.replace("-", _MINUS)


def unit(text: str) -> str:
    """Unit as typeset: N*m -> N·m, m/s^2 -> m/s²."""
    return text.replace("*", "·").replace("^2", "²")


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("validate.report", "templates"),
        # Always on: model paths, titles and details come from the user's files.
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters.update(number=number, fixed=fixed, unit=unit)
    return env


def render(results: Results, *, command: str, date: datetime, json_href: str | None) -> str:
    """The whole page as a string.

    Args:
        results: The run to show.
        command: The command line of the run, for provenance.
        date: When the run was made (aware datetime, shown in ISO 8601).
        json_href: Link from the page to the JSON results, or None for no link.
    """
    # (row number, name) of each failing check, for the banner's links to its row.
    failed = [(k, c.name) for k, c in enumerate(results.checks, start=1) if not c.passed]
    template = _environment().get_template("report.html.j2")
    return template.render(
        results=results,
        settings=results.settings,
        checks=results.checks,
        failed=failed,
        tracking=results.tracking,
        environment=results.environment,
        model_name=Path(results.environment.model_path).name,
        provenance=provenance.collect(command=command, date=date),
        figures=plots.figures(results),
        columns=TABLE_COLUMNS,
        table=results.table,
        json_href=json_href,
    )


def json_link(page: Path, json_path: Path) -> str:
    """Relative URL from the page to the JSON file."""
    relative = os.path.relpath(json_path.resolve(), page.resolve().parent)
    return quote(Path(relative).as_posix())
