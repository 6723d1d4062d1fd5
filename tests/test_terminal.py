"""A terminal that fits: wrapped to its width, PASS/FAIL coloured on a tty unless NO_COLOR,
`--summary`, short example-robot-data paths (validate.render.terminal, docs/report.md)."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from validate.__main__ import main
from validate.app import terminal as app_terminal
from validate.checks.check import Check
from validate.render import terminal, typeset
from validate.render.text import checks_table

LONG = "  check row  " + "word " * 40 + "FAIL"


def test_wrap_fits_every_line_and_keeps_the_words() -> None:
    text = f"short PASS\n{LONG}\n{' ' * 60}{'detail ' * 30}"
    fitted = terminal.wrap(text, 50)
    assert all(len(line) <= 50 for line in fitted.split("\n"))
    assert fitted.split() == text.split()
    assert fitted.split("\n")[0] == "short PASS"  # short lines as they were
    assert terminal.wrap(text, 1000) == text


def test_colour_and_none_for_a_pipe() -> None:
    assert terminal.colour("PASS: all; FAIL x") == "\x1b[32mPASS\x1b[0m: all; \x1b[31mFAIL\x1b[0m x"
    assert terminal.colour("PASSED FAILURE") == "PASSED FAILURE"  # whole words only
    assert terminal.fit(LONG, width=None, coloured=False) == LONG


def test_example_robot_data_paths_are_shown_from_the_package() -> None:
    path = (
        "/x/.venv/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots/"
        "ur_description/urdf/ur5_robot.urdf"
    )
    assert terminal.short_paths(f"model file {path} has") == (
        "model file example-robot-data:robots/ur_description/urdf/ur5_robot.urdf has"
    )
    assert terminal.short_paths("/home/me/robots/a.urdf") == "/home/me/robots/a.urdf"


@pytest.mark.parametrize(("no_color", "coloured"), [(None, True), ("1", False), ("", True)])
def test_show_colours_on_a_tty_unless_no_color(monkeypatch, capsys, no_color, coloured) -> None:
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    if no_color is None:
        monkeypatch.delenv("NO_COLOR", raising=False)
    else:
        monkeypatch.setenv("NO_COLOR", no_color)
    app_terminal.show("FAIL: 1 of 2")
    assert ("\x1b[31mFAIL" in capsys.readouterr().out) is coloured


def test_redirected_output_has_no_colour_and_is_not_wrapped(capsys) -> None:
    app_terminal.show(LONG)  # capsys: not a terminal
    assert capsys.readouterr().out == LONG + "\n"


def _pty(argv: list[str], env: dict[str, str], cwd) -> bytes:
    leader, follower = os.openpty()
    proc = subprocess.Popen(argv, stdout=follower, stderr=follower, env=env, cwd=cwd)
    os.close(follower)
    seen = bytearray()
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    proc.wait()
    return bytes(seen)


@pytest.mark.parametrize("no_color", [False, True])
def test_a_real_terminal_gets_colour_unless_no_color(tmp_path, no_color) -> None:
    env = {k: v for k, v in os.environ.items() if k != "NO_COLOR"}
    if no_color:
        env["NO_COLOR"] = "1"
    argv = [sys.executable, "-m", "validate", "crosscheck", "--erd", "double_pendulum_simple",
            "--states", "20", "--no-report", "--out", "o"]  # fmt: skip
    seen = _pty(argv, env, tmp_path)
    assert b"PASS" in seen
    assert (b"\x1b[32mPASS\x1b[0m" in seen) is not no_color
    shown = re.sub(r"\x1b\[\d+m", "", seen.decode().replace("\r", ""))
    # A fresh pty is 80 wide; only a word longer than that (a path) may stick out.
    assert all(len(line) <= 80 or len(line.split()) == 1 for line in shown.split("\n")), shown
    assert "example-robot-data:robots/double_pendulum_description/urdf/" in shown


@pytest.mark.slow
def test_summary_prints_the_verdict_and_the_failing_rows_only(tmp_path, capsys) -> None:
    # A first-order integrator fails three checks (README, "Reading a verdict").
    args = ["example3a", "--integrator", "euler", "--no-report", "--out", str(tmp_path)]
    assert main([*args, "--summary"]) == 1
    out = capsys.readouterr().out
    verdicts = [
        re.search(r"  (PASS|FAIL)(  x[\d.]+ the tolerance)?$", line) for line in out.split("\n")
    ]
    rows = [m.group(1) for m in verdicts if m]
    assert rows == ["FAIL"] * 3, out
    assert "FAIL: 3 of 29 checks failed: tracking: max end-effector error" in out
    assert "Book-style table" not in out and "model audit" not in out
    assert main(args) == 1  # without it: every row, the table
    full = capsys.readouterr().out
    assert "model audit: arm parameters" in full and "Book-style table" in full


def _check(value: float, tolerance: float, unit: str = "m") -> Check:
    return Check(
        name="tracking: max end-effector error", value=value, tolerance=tolerance, unit=unit,
        passed=value <= tolerance, meaning="m", detail="d", reason="r",
    )  # fmt: skip


def test_check_rows_use_the_pages_number_notation() -> None:
    """A failing value beside its tolerance in one notation with its ratio, as the page
    writes it (render/typeset), not 0.00112 beside 1e-06."""
    row = checks_table([_check(0.00112, 1e-6)])[1].split()
    assert row[-7:] == ["1.12e-03", "1e-06", "m", "FAIL", "x1120", "the", "tolerance"]
    value, tolerance = (shown.replace("&#8239;×&#8239;10<sup>", "e").rstrip("</sup>")
                        for shown in typeset.pair(0.00112, 1e-6))  # fmt: skip
    assert value.replace("\u2212", "-") == "1.12e-3" and tolerance.replace("\u2212", "-") == "1e-6"
    # Both plain where both read plain, as on the page.
    row = checks_table([_check(0.5, 0.15, "order")])[1].split()
    assert row[-7:] == ["0.5", "0.15", "order", "FAIL", "x3.33", "the", "tolerance"]
    assert typeset.pair(0.5, 0.15) == ("0.5", "0.15")


def test_compare_summary_prints_only_the_rows_that_differ(tmp_path, capsys) -> None:
    """`compare --summary`, as the other commands': what was compared, the rows that
    differ, the verdict; without it, every check."""
    import json

    a = tmp_path / "a.json"
    assert main(["example3a", "--no-report", "--json", str(a), "--out", str(tmp_path)]) == 0
    doc = json.loads(a.read_text("utf-8"))
    moved = next(c for c in doc["checks"] if c["name"] == "tracking: max end-effector error")
    moved["value"] *= 3  # far beyond its round-off bound, still within its tolerance
    b = tmp_path / "b.json"
    b.write_text(json.dumps(doc), "utf-8")
    capsys.readouterr()
    assert main(["compare", str(a), str(b), "--summary"]) == 1
    out = capsys.readouterr().out
    rows = [line for line in out.split("\n") if line.rstrip().endswith(("same", "MOVED"))]
    assert len(rows) == 1 and rows[0].lstrip().startswith("tracking: max end-effector error")
    assert out.rstrip().endswith("DIFFERENT: 1 moved beyond their bound: tracking: max "
                                 "end-effector error")  # fmt: skip
    assert "model audit" not in out and "versions" not in out
    assert main(["compare", str(a), str(b)]) == 1  # without it: every check, the versions
    full = capsys.readouterr().out
    assert "model audit: arm parameters" in full and "versions" in full
    assert main(["compare", str(a), str(a), "--summary"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("within their round-off bounds")
