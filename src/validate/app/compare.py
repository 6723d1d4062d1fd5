"""The `compare` command: two results files of one command, compared (docs/compare.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from validate import outputs
from validate.app.files import EXIT_FAIL, EXIT_PASS
from validate.app.terminal import show
from validate.compare.files import COMPARISON

# `--json -`: the comparison's JSON on stdout, in place of the text.
STDOUT = Path("-")


def compare(a: Path, b: Path, *, json_path: Path | None, summary: bool = False) -> int:
    """Compares results file `a` with `b`; prints the comparison (with `summary`, only
    the rows that differ and the verdict), or its JSON with `json_path` "-", and writes
    the JSON to `json_path` otherwise; the text fitted to the terminal.

    Returns EXIT_PASS when the evidence is the same, EXIT_FAIL when a verdict changed or
    a number moved beyond its round-off bound.

    Raises:
        ValidateError: a file missing or not a results file, two files that are not
            comparable, or a `json_path` that is not ours to write; before any output.
    """
    from validate import compare as cmp
    from validate.render import compare_text

    sides = cmp.load(a), cmp.load(b)
    if json_path is not None and json_path != STDOUT:
        outputs.refuse_foreign_results(
            json_path, inputs=(a, b), ours=_is_comparison, what="a comparison validate wrote"
        )
    found = cmp.compare(*sides)
    if json_path == STDOUT:
        print(found.to_json(), end="")
    else:
        show(compare_text.summary(found) if summary else compare_text.comparison(found))
        if json_path is not None:
            outputs.ensure_writable_dir(json_path.parent)
            outputs.write_atomic(json_path, found.to_json())
            print(f"\nwrote {json_path}")
    return EXIT_PASS if found.same else EXIT_FAIL


def _is_comparison(doc: Any) -> bool:
    return isinstance(doc, dict) and doc.get("command") == COMPARISON
