"""Wrong models must FAIL naming the check that catches them; look-alikes must PASS.

The mutants are data (tests/mutants/mutants.toml): text replacements on models/twolink.xml.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from validate.__main__ import main

MUTANTS = tomllib.loads((Path(__file__).parent / "mutants" / "mutants.toml").read_text("utf-8"))


def _run(model: Path, out: Path) -> tuple[int, dict]:
    code = main(["example3a", "--model", str(model), "--out", str(out), "--no-report"])
    return code, json.loads((out / "example3a.json").read_text("utf-8"))


@pytest.mark.parametrize("spec", MUTANTS["mutant"], ids=[m["name"] for m in MUTANTS["mutant"]])
def test_mutant_fails_with_the_check_named(spec, mutant, tmp_path, capsys) -> None:
    code, doc = _run(mutant(*map(tuple, spec["replace"])), tmp_path / "out")
    printed = capsys.readouterr().out
    verdict = next(line for line in printed.splitlines() if line.startswith(("PASS", "FAIL")))
    failed = sorted(c["name"] for c in doc["checks"] if not c["passed"])
    assert code == 1, f"{spec['name']}: exit {code}, checks failed: {failed}"
    assert failed == sorted(spec["fails"]), f"{spec['name']}: failed {failed}"
    for name in spec["fails"]:
        assert name in verdict, f"{spec['name']}: verdict line does not name {name!r}: {verdict}"


@pytest.mark.parametrize(
    "spec", MUTANTS["lookalike"], ids=[m["name"] for m in MUTANTS["lookalike"]]
)
def test_lookalike_passes(spec, mutant, tmp_path, capsys) -> None:
    code, doc = _run(mutant(*map(tuple, spec["replace"])), tmp_path / "out")
    failed = [(c["name"], c["detail"]) for c in doc["checks"] if not c["passed"]]
    assert code == 0, f"{spec['name']} raised a false alarm: {failed}"
