"""validate.testing: the assertions users put in their own test suites."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import ROOT

from validate.crosscheck.erd import find
from validate.errors import ValidateError
from validate.task.scenario import default_model_path
from validate.testing import assert_inverse_dynamics_agree, assert_scenario_passes


# docs/testing.md's example test, word for word: a user copies it for their own model.
def test_double_pendulum_inverse_dynamics_agree():
    # example-robot-data's double pendulum: its boxes overlap (MuJoCo makes contact
    # forces) and its joints are damped (RNEA has no damping); the model means both.
    assert_inverse_dynamics_agree(
        find("double_pendulum_simple"),
        states=200,
        seed=0,
        atol=1e-9,
        rtol=1e-9,
        allow=("contacts", "damping"),
    )


def test_docs_show_the_example_test_word_for_word() -> None:
    page = (ROOT / "docs" / "testing.md").read_text("utf-8")
    shown = page.split("```python\n", 1)[1].split("```", 1)[0]
    here = Path(__file__).read_text("utf-8")
    start = here.index("def test_double_pendulum_inverse_dynamics_agree")
    example = here[start : here.index("\n\n\n", start)] + "\n"
    assert example in shown, "docs/testing.md no longer shows this file's example test"
    # Its imports are real: the page's code runs as shown (defining, not running, the test).
    namespace: dict[str, object] = {}
    exec(compile(shown, "docs/testing.md", "exec"), namespace)
    assert callable(namespace["test_double_pendulum_inverse_dynamics_agree"])


def test_failure_names_the_largest_gap_and_its_attribution() -> None:
    with pytest.raises(AssertionError) as caught:
        assert_inverse_dynamics_agree(find("double_pendulum_simple"), states=200)
    message = str(caught.value)
    assert "mj_inverse and RNEA disagree on" in message and "as loaded" in message
    assert "largest gap" in message and "at joint" in message and "state" in message
    assert "contacts off leaves 0.2" in message and "damping off leaves" in message
    assert "pass allow=('contacts', 'damping')" in message


def test_allowing_too_little_still_fails() -> None:
    with pytest.raises(AssertionError, match=r"with contacts off: largest gap 0\.2"):
        assert_inverse_dynamics_agree(find("double_pendulum_simple"), states=200,
                                      allow=("contacts",))  # fmt: skip


def test_libraries_that_read_different_dynamics_fail(tmp_path) -> None:
    text = find("double_pendulum_simple").read_text()
    bounded = tmp_path / "bounded.urdf"
    bounded.write_text(text.replace('name="2dof_planar">', 'name="2dof_planar"><mujoco>'
                                    '<compiler boundmass="0.25"/></mujoco>', 1))  # fmt: skip
    with pytest.raises(AssertionError, match="rigid-body dynamics after attribution"):
        assert_inverse_dynamics_agree(bounded, states=100, allow=("contacts", "damping"))


def test_options_are_keyword_only_and_bad_input_is_a_validate_error() -> None:
    with pytest.raises(TypeError):
        assert_inverse_dynamics_agree(default_model_path(), 100)  # type: ignore[misc]
    with pytest.raises(ValidateError, match="unknown effect 'friction'"):
        assert_inverse_dynamics_agree(default_model_path(), allow=("friction",))
    with pytest.raises(ValidateError, match="does not exist"):
        assert_inverse_dynamics_agree("no/such.urdf")


def test_scenario_assertion_passes_and_fails_naming_the_check(mutant) -> None:
    results = assert_scenario_passes("horizontal")
    assert results.passed and results.settings.profile == "trapezoid"
    heavier = mutant(('mass="4.535"', 'mass="4.6"'))  # m2 + 1.4 %
    with pytest.raises(AssertionError, match="model audit: arm parameters"):
        assert_scenario_passes("horizontal", model=heavier)
