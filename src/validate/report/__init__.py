"""The HTML report: one self-contained page (inline SVG figures, inline styles, no script).

The page reads only the Results; no physics is computed here. jinja2 and matplotlib are
imported when a page is written, not when this package is imported, so the CLI's
start-up and its refusals of bad input stay fast.
"""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from validate import files
from validate.errors import ValidateError
from validate.results import Results

# Written into every page; an existing file without it is not ours to replace.
MARKER = '<meta name="generator" content="validate report">'


def page_path(json_path: Path) -> Path:
    """The page beside the JSON results: the same name with .html.

    Raises:
        ValidateError: when the JSON path itself ends in .html.
    """
    page = json_path.with_suffix(".html")
    if page == json_path:
        raise ValidateError(
            f"--json {json_path} ends in .html, which is the report's name; use .json"
        )
    return page


def refuse_foreign(page: Path) -> None:
    """An existing page may be replaced by a new one, never a file of the user's.

    Raises:
        ValidateError: when `page` is a directory, or a file this harness did not write.
    """
    if page.is_dir():
        raise ValidateError(f"report {page} is a directory; move it or choose another --json")
    if not page.exists():
        return
    try:
        with page.open(encoding="utf-8") as f:
            ours = MARKER in f.read(4096)
    except (OSError, UnicodeDecodeError):
        ours = False
    if not ours:
        raise ValidateError(
            f"refusing to overwrite {page}: it is not a validate report; move it away, "
            "choose another --json path, or pass --no-report"
        )


def render(
    results: Results, page: Path, *, command: str, date: datetime, json_path: Path | None
) -> str:
    """The page's HTML, for writing at `page`.

    Args:
        results: The run to show; a failing run gets its page too, marked FAIL.
        page: Where the HTML will be written (the JSON link is relative to it).
        command: The command line of the run, for provenance.
        date: When the run was made (aware datetime).
        json_path: The JSON results to link to, or None.
    """
    from validate.report import html

    href = html.json_link(page, json_path) if json_path is not None else None
    return html.render(results, command=command, date=date, json_href=href)


def write(
    results: Results, page: Path, *, command: str, date: datetime, json_path: Path | None
) -> None:
    """Renders the page and writes it atomically (temporary file, then rename)."""
    text = render(results, page, command=command, date=date, json_path=json_path)
    files.write_atomic(page, text)
