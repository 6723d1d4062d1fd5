"""The two results files of `python -m validate compare`: read, told apart by the command
that wrote them, refused when they cannot be compared.

A file names its command in its top-level `command` (docs/json.md); a file written before
that field existed is told apart by its keys.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from validate.compare import bounds
from validate.errors import ValidateError
from validate.results import Command

# What `command` a comparison file says it is: `compare` refuses to compare comparisons.
COMPARISON = "compare"


@dataclass(frozen=True)
class Side:
    """One results file.

    Attributes:
        path: The file as given.
        doc: Its JSON.
        command: The command that wrote it.
        subject: What it is of, which both files must share: the scenario's name, or the
            cross-checked model's file name (and the `--against` file's).
    """

    path: Path
    doc: dict[str, Any]
    command: Command
    subject: str


def load(path: Path) -> Side:
    """Reads a results file of any command.

    Raises:
        ValidateError: missing, unreadable, not JSON, or not a validate results file.
    """
    try:
        text = path.read_text("utf-8")
    except FileNotFoundError:
        raise ValidateError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ValidateError(f"{path} is a directory; give a results file (.json)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValidateError(f"cannot read {path}: {exc}") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValidateError(f"{path} is not JSON ({exc.msg}, line {exc.lineno})") from None
    if not (isinstance(doc, dict) and "checks" in doc and "passed" in doc):
        if isinstance(doc, dict) and doc.get("command") == COMPARISON:
            raise ValidateError(f"{path} is a comparison, not a results file")
        raise ValidateError(f"{path} is not a validate results file (no checks and verdict)")
    command = command_of(doc, path)
    side = Side(path, doc, command, _subject(doc, command, path))
    _refuse_incomplete(side)
    return side


CHECK_FIELDS = ("name", "passed", "value", "tolerance", "unit")
ROW_FIELDS = ("robot", "verdict", "dof", "explained_by")


def _refuse_incomplete(side: Side) -> None:
    """Reads every field the comparison will, so a truncated or hand-edited file is
    refused here, with its name, and not halfway through the comparison.

    Raises:
        ValidateError: a field missing or of the wrong type.
    """
    doc = side.doc
    try:
        for c in doc["checks"]:
            _ = [c[k] for k in CHECK_FIELDS]
            _number(c["value"], c["name"])
            _number(c["tolerance"], c["name"])
        bounds.unit_bounds(doc, side.command)
        bounds.check_bounds(doc, side.command)
        if side.command is Command.CROSSCHECK_SWEEP:
            found = [n for row in doc["rows"] for n in bounds.row_numbers(row)]
            _ = [row[k] for row in doc["rows"] for k in ROW_FIELDS]
        else:
            found = bounds.numbers(doc, side.command)
        for n in found:
            _number(n.value, n.name)
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as exc:
        raise ValidateError(
            f"{side.path}: an incomplete `{side.command}` results file "
            f"({type(exc).__name__}: {exc})"
        ) from None


def _number(value: object, name: str) -> None:
    """A JSON number, or null (a non-finite measurement)."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
        raise ValueError(f"{name} is {value!r}, not a number")


def command_of(doc: dict[str, Any], path: Path) -> Command:
    """The command that wrote `doc`: its `command`, or for an older file its keys."""
    if "command" in doc:
        try:
            return Command(doc["command"])
        except ValueError:
            raise ValidateError(f"{path}: unknown command {doc['command']!r}") from None
    if "rows" in doc and "n_states" in doc:
        return Command.CROSSCHECK_SWEEP
    if "model_format" in doc and "plain" in doc:
        return Command.CROSSCHECK
    if "engines" in doc and "sweep" in doc:
        return Command.ENGINES
    if "settings" in doc and "tracking" in doc:
        return Command.RUN
    if "settings" in doc and "convergence" in doc:
        return Command.CONVERGENCE
    raise ValidateError(f"{path}: cannot tell which command wrote it (no `command` field)")


def _subject(doc: dict[str, Any], command: Command, path: Path) -> str:
    try:
        if command is Command.CROSSCHECK_SWEEP:
            return "example-robot-data"
        if command is Command.CROSSCHECK:
            against = doc.get("against")
            name = Path(doc["model_path"]).name
            return name if against is None else f"{name} against {Path(against).name}"
        return str(doc["settings"]["scenario"])
    except (KeyError, TypeError):
        raise ValidateError(f"{path}: a {command} results file without its subject") from None


def refuse_incomparable(a: Side, b: Side) -> None:
    """Two files are compared only when the same command wrote them of the same subject.

    Raises:
        ValidateError: different commands, scenarios or models.
    """
    if a.command is not b.command:
        raise ValidateError(
            f"{a.path} is of `{a.command}` and {b.path} of `{b.command}`: compare two results "
            "files of the same command"
        )
    if a.subject != b.subject:
        what = "models" if a.command is Command.CROSSCHECK else "scenarios"
        raise ValidateError(
            f"{a.path} and {b.path} are of different {what} ({a.subject} and {b.subject}): "
            "compare two runs of the same one"
        )
