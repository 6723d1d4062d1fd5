"""Shared fixtures of the test suite.

What the tests compare against comes from the package, typed nowhere else: the book's arm
is the shipped Example 3A's [arm], the model is the shipped models/twolink.xml. The runs
several tests look at -- Example 3A through the pipeline and through the CLI, and Example
3A on a mutated model -- run once per session; tests only read them.
"""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from helpers import assert_close

from validate import pipeline
from validate.__main__ import main
from validate.arm.params import Arm
from validate.results import Results
from validate.task import scenario

MODEL = scenario.default_model_path()

Replacement = tuple[str, str]


@pytest.fixture(name="assert_close", scope="session")
def _assert_close() -> Callable[..., None]:
    """The suite's one numeric comparison: assert_close(actual, expected, atol=, rtol=, msg=)."""
    return assert_close


@pytest.fixture(scope="session")
def model_path() -> Path:
    """The shipped models/twolink.xml."""
    return MODEL


@pytest.fixture(scope="session")
def example3a() -> scenario.Scenario:
    return scenario.load_named("example3a")


@pytest.fixture(scope="session")
def book_arm(example3a: scenario.Scenario) -> Arm:
    """The book's arm: l1 = l2 = 1 m, m1 = 2.268 kg, m2 = 4.535 kg, g = 9.8 m/s^2, as the
    shipped Example 3A declares it (tests/test_scenario.py checks those numbers)."""
    return example3a.arm


@pytest.fixture(scope="session")
def example3a_results(example3a: scenario.Scenario) -> Results:
    """One full run of Example 3A on the shipped model, shared by the check tests."""
    return pipeline.run(example3a, model_path=MODEL)


@dataclass(frozen=True)
class CliRun:
    """One run of the command line: exit status, what it printed, the folder it wrote."""

    code: int
    out: str
    err: str
    folder: Path

    def doc(self, name: str = "example3a") -> dict[str, Any]:
        """The results file NAME.json it wrote."""
        return json.loads((self.folder / f"{name}.json").read_text("utf-8"))


@pytest.fixture(scope="session")
def example3a_cli(tmp_path_factory: pytest.TempPathFactory) -> CliRun:
    """`python -m validate example3a --out DIR` in its own process, once: its JSON and page
    in DIR are shared by every test that looks at them; copy DIR before writing into it."""
    folder = tmp_path_factory.mktemp("example3a-cli")
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "example3a", "--out", str(folder)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    return CliRun(proc.returncode, proc.stdout, proc.stderr, folder)


def _mutated(replacements: Iterable[Replacement]) -> str:
    """The shipped model's text with each (old, new) replaced; fails if an `old` is absent."""
    text = MODEL.read_text("utf-8")
    for old, new in replacements:
        assert old in text, f"mutation pattern {old!r} not found in {MODEL}"
        text = text.replace(old, new)
    return text


@pytest.fixture
def mutant(tmp_path: Path) -> Callable[..., Path]:
    """Writes a copy of models/twolink.xml with text replaced; fails if a pattern is absent."""

    def make(*replacements: Replacement, name: str = "mutant.xml") -> Path:
        path = tmp_path / name
        path.write_text(_mutated(replacements), "utf-8")
        return path

    return make


@pytest.fixture(scope="session")
def _mutant_models(tmp_path_factory: pytest.TempPathFactory) -> Callable[..., Path]:
    """One file per distinct mutation, written once."""
    written: dict[tuple[Replacement, ...], Path] = {}

    def path_of(replacements: tuple[Replacement, ...]) -> Path:
        if replacements not in written:
            path = tmp_path_factory.mktemp("mutant") / "mutant.xml"
            path.write_text(_mutated(replacements), "utf-8")
            written[replacements] = path
        return written[replacements]

    return path_of


@pytest.fixture(scope="session")
def mutant_results(
    _mutant_models: Callable[..., Path], example3a: scenario.Scenario
) -> Callable[..., Results]:
    """mutant_results((old, new), ...): pipeline.run of Example 3A on the shipped model with
    those replacements, run once per distinct mutation however many tests look at it."""
    done: dict[tuple[Replacement, ...], Results] = {}

    def run(*replacements: Replacement) -> Results:
        key = tuple((old, new) for old, new in replacements)
        if key not in done:
            done[key] = pipeline.run(example3a, model_path=_mutant_models(key))
        return done[key]

    return run


@pytest.fixture(scope="session")
def mutant_cli(
    _mutant_models: Callable[..., Path], tmp_path_factory: pytest.TempPathFactory
) -> Callable[..., CliRun]:
    """mutant_cli((old, new), ...): `python -m validate example3a --model MUTANT --no-report`
    in-process, once per distinct mutation: exit status, printed text, results folder."""
    done: dict[tuple[Replacement, ...], CliRun] = {}

    def run(*replacements: Replacement) -> CliRun:
        key = tuple((old, new) for old, new in replacements)
        if key not in done:
            model = _mutant_models(key)
            folder = tmp_path_factory.mktemp("mutant-cli")
            out, err = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                code = main(["example3a", "--model", str(model), "--out", str(folder),
                             "--no-report"])  # fmt: skip
            done[key] = CliRun(code, out.getvalue(), err.getvalue(), folder)
        return done[key]

    return run
