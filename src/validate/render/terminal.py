"""The terminal's text made to fit it: short paths, lines wrapped to its width, PASS and
FAIL coloured, and the short form of a table of checks (`--summary`). See
docs/report.md#the-terminal.

Pure functions of the text; whether stdout is a terminal, its width and `NO_COLOR` are
the caller's (`validate.app.terminal`) to tell.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Sequence

from validate.checks.check import Check

# example-robot-data's files, wherever the package is installed (a venv's site-packages,
# cmeel.prefix): shown from the package's data folder on, e.g.
# example-robot-data:robots/ur_description/urdf/ur5_robot.urdf.
_ERD = re.compile(r"(?<![\w.-])/\S*?/share/example-robot-data/(?=robots/)")
_VERDICT = re.compile(r"\b(PASS|FAIL)\b")
_COLOURS = {"PASS": "\x1b[32m", "FAIL": "\x1b[31m"}  # green, red
_RESET = "\x1b[0m"


def short_paths(text: str) -> str:
    """`text` with example-robot-data's absolute paths relative to the package."""
    return _ERD.sub("example-robot-data:", text)


def wrap(text: str, width: int) -> str:
    """Each line longer than `width` wrapped at spaces, its continuation indented as the
    line is; a deeply indented line (a check's detail under its row) is re-indented by
    6 so that it keeps most of the width."""
    out = []
    for line in text.split("\n"):
        if len(line) <= width:
            out.append(line)
            continue
        body = line.lstrip(" ")
        indent = " " * (len(line) - len(body))
        if len(indent) > width // 3:
            indent = " " * 6
        out += textwrap.wrap(
            body, width=width, initial_indent=indent, subsequent_indent=indent + "  ",
            break_long_words=False, break_on_hyphens=False,
        ) or [line]  # fmt: skip
    return "\n".join(out)


def colour(text: str) -> str:
    """PASS in green and FAIL in red (ANSI), every whole word of them."""
    return _VERDICT.sub(lambda m: f"{_COLOURS[m.group(1)]}{m.group(1)}{_RESET}", text)


def fit(text: str, *, width: int | None, coloured: bool) -> str:
    """The text for a terminal `width` columns wide (None: as it is, for a pipe or a file),
    coloured or not; example-robot-data's paths shortened either way."""
    text = short_paths(text)
    if width is not None:
        text = wrap(text, width)
    return colour(text) if coloured else text


def summary(title: str, checks: Sequence[Check], verdict: str) -> str:
    """`--summary`: the title, the failing checks' rows with what each found, the verdict."""
    from validate.render.text import checks_table

    failed = [c for c in checks if not c.passed]
    lines = [title]
    if failed:
        lines += ["", *checks_table(failed)]
    return "\n".join([*lines, "", verdict])
