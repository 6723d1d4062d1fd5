"""Runs are reproducible and outputs are safe: byte-identical JSON, atomic replacement,
failed runs leave earlier results alone."""

from __future__ import annotations

import os

import pytest

from validate import outputs
from validate.__main__ import main


def test_two_runs_give_byte_identical_json(tmp_path, capsys) -> None:
    """The JSON holds no timestamps or timings, so nothing in it may vary between runs."""
    first, second = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["example3a", "--no-report", "--json", str(first)]) == 0
    assert main(["example3a", "--no-report", "--json", str(second)]) == 0
    assert first.read_bytes() == second.read_bytes()


def test_a_refused_run_leaves_the_earlier_results_alone(tmp_path, capsys) -> None:
    out = tmp_path / "reports"
    assert main(["example3a", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["example3a", "--out", str(out), "--dt", "0.0003"]) == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_interrupted_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "results.json"
    target.write_text("old, complete")

    def fail(*args, **kwargs):
        raise KeyboardInterrupt  # as if the user pressed Ctrl-C between write and rename

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(KeyboardInterrupt):
        outputs.write_atomic(target, "new")
    assert target.read_text() == "old, complete"
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]


def test_write_atomic_replaces_completely(tmp_path) -> None:
    target = tmp_path / "results.json"
    target.write_text("x" * 10_000)
    outputs.write_atomic(target, "short")
    assert target.read_text() == "short"


def test_written_files_get_the_ordinary_mode(tmp_path) -> None:
    """Not mkstemp's private 0600: as open() would create them, and kept on replacement."""
    fresh = tmp_path / "fresh.json"
    outputs.write_atomic(fresh, "{}")
    umask = os.umask(0)
    os.umask(umask)
    assert fresh.stat().st_mode & 0o777 == 0o666 & ~umask
    fresh.chmod(0o640)
    outputs.write_atomic(fresh, "{}")
    assert fresh.stat().st_mode & 0o777 == 0o640
