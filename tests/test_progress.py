"""Progress of long work: on a terminal's stderr only, never redirected, never on stdout
(validate.app.progress, docs/report.md#progress)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import pytest

from validate.app import progress

# What a progress update looks like: "COMMAND: WHAT  k/N".
UPDATE = re.compile(rb"crosscheck --erd all: \S+  (\d+)/(\d+)")


def _on_a_pty(argv: list[str], *, cwd=None) -> tuple[bytes, int]:
    """Runs `argv` with stdout and stderr on one pseudo-terminal: what it showed, its status."""
    leader, follower = os.openpty()
    proc = subprocess.Popen(
        argv, stdin=subprocess.DEVNULL, stdout=follower, stderr=follower, cwd=cwd
    )
    os.close(follower)
    seen = bytearray()
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not chunk:
            break
        seen += chunk
    os.close(leader)
    return bytes(seen), proc.wait()


def test_the_bar_draws_what_k_of_n_and_the_time_on_a_terminal_only(tmp_path) -> None:
    script = (
        "import time\n"
        "from validate.app.progress import bar\n"
        "with bar('sweep') as p:\n"
        "    for k in range(12):\n"
        "        p(f'robot{k}', k, 12); time.sleep(0.01)\n"
        "print('done')\n"
    )
    seen, status = _on_a_pty([sys.executable, "-c", script])
    assert status == 0, seen
    updates = re.findall(rb"sweep: robot(\d+)  (\d+)/12 \|.*?\| 00:0\d", seen)
    assert [int(k) for k, _ in updates] == list(range(12))
    assert all(k == done for k, done in updates)
    # Redirected: the same program prints only its own output.
    quiet = subprocess.run([sys.executable, "-c", script], capture_output=True, check=True)
    assert quiet.stdout == b"done\n" and quiet.stderr == b""


def test_no_progress_off_a_terminal(capsys) -> None:
    with progress.bar("x") as p:
        p("a", 0, 2)
        p("b", 1, 2)
    assert capsys.readouterr() == ("", "")


@pytest.mark.slow
def test_crosscheck_erd_all_shows_its_progress_on_a_pty_and_none_redirected(tmp_path) -> None:
    # The measure: the whole sweep (about 15 s), at least 10 updates on a terminal.
    started = time.perf_counter()
    argv = [sys.executable, "-m", "validate", "crosscheck", "--erd", "all", "--states", "200"]
    seen, status = _on_a_pty(argv, cwd=tmp_path)
    updates = UPDATE.findall(seen)
    assert status in (0, 1), seen[-2000:]
    assert len(updates) >= 10, seen[:2000]
    # Each robot counted in order (tqdm redraws a slow robot's line once a second, so a
    # count may repeat on a loaded machine, never go back).
    counts = [int(k) for k, _ in updates]
    assert counts == sorted(counts) and len(set(counts)) >= 10
    assert int(updates[-1][0]) == int(updates[-1][1]) - 1
    assert b"example-robot-data: " in seen
    assert time.perf_counter() - started < 120
    # Redirected: no update on either stream, and the summary unchanged in form.
    quiet = subprocess.run(argv, capture_output=True, cwd=tmp_path)
    assert quiet.returncode == status
    assert not UPDATE.search(quiet.stdout + quiet.stderr) and b"\r" not in quiet.stdout
    assert quiet.stderr == b""
