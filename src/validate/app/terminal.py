"""What the commands print, fitted to where it goes (validate.render.terminal): on a
terminal, wrapped to its width and with PASS and FAIL coloured (unless `NO_COLOR` is set,
https://no-color.org); into a pipe or a file, as it is."""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Sequence

from validate.checks.check import Check
from validate.render import terminal


def show(text: str) -> None:
    """Prints `text` to stdout, fitted to it."""
    tty = sys.stdout.isatty()
    width = shutil.get_terminal_size().columns if tty else None
    coloured = tty and not os.environ.get("NO_COLOR")
    print(terminal.fit(text, width=width, coloured=coloured))


def show_checks(
    full: str, *, title: str, checks: Sequence[Check], verdict: str, summary: bool
) -> None:
    """Prints a command's whole text, or with `summary` (`--summary`) only its title, its
    failing checks and its verdict."""
    show(terminal.summary(title, checks, verdict) if summary else full)
