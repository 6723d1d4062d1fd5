"""Wrong models must FAIL naming the check that catches them; look-alikes must PASS.

The mutants are data (tests/mutants/mutants.toml): text replacements on models/twolink.xml,
each run once through `python -m validate example3a --model MUTANT` (the mutant_cli
fixture) however many tests look at it.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from validate.checks import convergence
from validate.checks.check import CheckId, convergence_order_id

MUTANTS = tomllib.loads((Path(__file__).parent / "mutants" / "mutants.toml").read_text("utf-8"))


def _replacements(spec: dict) -> tuple[tuple[str, str], ...]:
    return tuple((old, new) for old, new in spec["replace"])


def test_every_check_the_mutants_name_exists() -> None:
    """The names in `fails` are data: a renamed check must break this test, not leave a
    mutant expecting a name no check has."""
    orders = {convergence_order_id(v.label) for v in convergence.VARIANTS}
    known = {c.value for c in CheckId} | orders
    for spec in MUTANTS["mutant"]:
        unknown = sorted(set(spec["fails"]) - known)
        assert not unknown, f"{spec['name']}: no check is called {unknown}"


@pytest.mark.parametrize("spec", MUTANTS["mutant"], ids=[m["name"] for m in MUTANTS["mutant"]])
def test_mutant_fails_with_the_check_named(spec, mutant_cli) -> None:
    run = mutant_cli(*_replacements(spec))
    verdict = next(line for line in run.out.splitlines() if line.startswith(("PASS", "FAIL")))
    failed = sorted(c["name"] for c in run.doc()["checks"] if not c["passed"])
    assert run.code == 1, f"{spec['name']}: exit {run.code}, checks failed: {failed}"
    assert failed == sorted(spec["fails"]), f"{spec['name']}: failed {failed}"
    for name in spec["fails"]:
        assert name in verdict, f"{spec['name']}: verdict line does not name {name!r}: {verdict}"


@pytest.mark.parametrize(
    "spec", MUTANTS["lookalike"], ids=[m["name"] for m in MUTANTS["lookalike"]]
)
def test_lookalike_passes(spec, mutant_cli) -> None:
    run = mutant_cli(*_replacements(spec))
    failed = [(c["name"], c["detail"]) for c in run.doc()["checks"] if not c["passed"]]
    assert run.code == 0, f"{spec['name']} raised a false alarm: {failed}"


# Written out rather than data: a wrong model must FAIL, naming the check that catches it.
@pytest.mark.parametrize(
    ("replacement", "failing"),
    [
        (('mass="4.535"', 'mass="4.58035"'), CheckId.ARM_PARAMETERS),  # m2 + 1 %
        (('gravity="0 -9.8 0"', 'gravity="0 -9.81 0"'), CheckId.ARM_PARAMETERS),
        (('damping="0"', 'damping="0.1"'), CheckId.TORQUE_MJ_INVERSE),
        (('<motor gear="1"', '<motor gear="2"'), CheckId.TRACKING),
    ],
    ids=["m2+1%", "g=9.81", "damping", "gear2"],
)
def test_wrong_model_fails_with_the_check_named(mutant_cli, replacement, failing) -> None:
    run = mutant_cli(replacement)
    assert run.code == 1
    assert "FAIL: " in run.out and failing in run.out.split("FAIL: ")[-1]
    doc = run.doc()
    assert doc["passed"] is False
    assert not next(c for c in doc["checks"] if c["name"] == failing)["passed"]
