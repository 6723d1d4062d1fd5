"""What every command does with its outputs: refuse foreign files, write, say so.

The exit status too: 0 when every check passes, 1 when any fails, 2 for bad input.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from validate import outputs

EXIT_PASS, EXIT_FAIL, EXIT_BAD_INPUT = 0, 1, 2


def refuse_foreign(json_path: Path, *, inputs: Sequence[Path], report: bool) -> Path | None:
    """Refuses a results file (or its page) that is not ours to replace, or one of the
    command's `inputs`; returns the page's path, or None without `report`."""
    outputs.refuse_foreign_results(json_path, inputs=list(inputs))
    page = outputs.page_path(json_path) if report else None
    if page is not None:
        outputs.refuse_foreign_page(page)
    return page


def write(
    json_path: Path,
    json_text: str,
    page: Path | None,
    page_text: str | None,
    *,
    then: Callable[[], None] | None = None,
) -> None:
    """Writes the results, then the page. Both are made before this is called, so a failure
    while drawing cannot leave a new JSON beside an old page; `then` is called once the
    results are written, before the page (from then on they name what they ran)."""
    outputs.write_atomic(json_path, json_text)
    if then is not None:
        then()
    if page is not None and page_text is not None:
        outputs.write_atomic(page, page_text)


def print_written(json_path: Path, page: Path | None) -> None:
    print(f"\nwrote {json_path}")
    if page is not None:
        print(f"wrote {page}")


def publish(
    json_path: Path,
    page: Path | None,
    json_text: str,
    *,
    draw: Callable[[Path], str],
    show: Callable[[], None],
    passed: bool,
) -> int:
    """A command's last steps: draws the page at `page` (when asked for one), writes the
    results and then the page (:func:`write`), shows the text (`show`), says what was
    written; the exit status of `passed`."""
    page_text = draw(page) if page is not None else None
    write(json_path, json_text, page, page_text)
    show()
    print_written(json_path, page)
    return EXIT_PASS if passed else EXIT_FAIL
