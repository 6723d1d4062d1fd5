"""Shared fixtures and the one assertion helper of the test suite."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from validate import pipeline
from validate.results import Results
from validate.task import scenario

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "twolink.xml"


def assert_close(actual, expected, *, atol: float, rtol: float, msg: str) -> None:
    """np.testing.assert_allclose that always states both tolerances and what is compared."""
    np.testing.assert_allclose(actual, expected, atol=atol, rtol=rtol, err_msg=msg)


@pytest.fixture(scope="session")
def example3a() -> scenario.Scenario:
    return scenario.load_named("example3a")


@pytest.fixture(scope="session")
def example3a_results(example3a: scenario.Scenario) -> Results:
    """One full run of Example 3A on the shipped model, shared by the check tests."""
    return pipeline.run(example3a, model_path=MODEL)


@pytest.fixture
def mutant(tmp_path: Path):
    """Writes a copy of models/twolink.xml with text replaced; fails if a pattern is absent."""

    def make(*replacements: tuple[str, str], name: str = "mutant.xml") -> Path:
        text = MODEL.read_text("utf-8")
        for old, new in replacements:
            assert old in text, f"mutation pattern {old!r} not found in {MODEL}"
            text = text.replace(old, new)
        path = tmp_path / name
        path.write_text(text, "utf-8")
        return path

    return make
