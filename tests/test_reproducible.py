"""Runs are reproducible and outputs are safe: byte-identical JSON, atomic replacement,
failed runs leave earlier results alone."""

from __future__ import annotations

import os
import shutil

import pytest

from validate import outputs
from validate.__main__ import main


def test_two_runs_give_byte_identical_json(example3a_cli, tmp_path, capsys) -> None:
    """The JSON holds no timestamps or timings, so nothing in it may vary between runs: the
    shared run (its own process) and one here."""
    first, second = example3a_cli.folder / "example3a.json", tmp_path / "b.json"
    assert example3a_cli.code == 0, example3a_cli.err
    assert main(["example3a", "--no-report", "--json", str(second)]) == 0
    assert first.read_bytes() == second.read_bytes()


def test_a_refused_run_leaves_the_earlier_results_alone(example3a_cli, tmp_path, capsys) -> None:
    """The earlier results: a copy of the shared run's JSON and page."""
    out = tmp_path / "reports"
    assert example3a_cli.code == 0, example3a_cli.err
    shutil.copytree(example3a_cli.folder, out)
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
