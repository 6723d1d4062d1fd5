"""The book-equations checks can fail: a changed transcription changes the verdict.

The set of misprints found is held to the set the transcription expects, so a printed
form that starts to agree (here: replaced by its corrected form) or one that stops (a
correct form given a wrong term) fails, through the pipeline and the CLI. (3.14) and
(3.21) are transcribed apart from closed_form, so a slip in either is seen.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect

import numpy as np
import pytest

from validate import pipeline
from validate.__main__ import main
from validate.arm import closed_form, printed_equations
from validate.checks import equations, tolerances_terms
from validate.checks.check import CheckId, find


def _replaced(monkeypatch: pytest.MonkeyPatch, eq_id: str, form: printed_equations.Form) -> None:
    """EQUATIONS as the checks read it, with equation `eq_id` transcribed as `form`."""
    patched = tuple(
        dataclasses.replace(e, forms=(form,)) if e.id == eq_id else e for e in equations.EQUATIONS
    )
    monkeypatch.setattr(equations, "EQUATIONS", patched)


def _by_id(eq_id: str) -> printed_equations.PrintedEquation:
    return next(e for e in printed_equations.EQUATIONS if e.id == eq_id)


def _verdicts(example3a, model_path):
    checks = pipeline.run(example3a, model_path=model_path).checks
    return find(checks, CheckId.BOOK_EQUATIONS_MISPRINTS), find(checks, CheckId.BOOK_EQUATIONS)


def test_the_shipped_transcription_passes_both(example3a_results) -> None:
    misprints = find(example3a_results.checks, CheckId.BOOK_EQUATIONS_MISPRINTS)
    kept = find(example3a_results.checks, CheckId.BOOK_EQUATIONS)
    assert misprints.passed and misprints.value == 0.0, misprints.detail
    assert (misprints.tolerance, misprints.unit) == (0.0, "equations")
    assert misprints.reason == tolerances_terms.EQUATIONS_MISPRINTS.reason
    assert "(3.13), (3.19), (3.20)" in misprints.detail
    assert kept.passed and kept.value <= kept.tolerance, kept.detail


def test_a_misprint_transcribed_as_its_correction_fails(example3a, model_path, monkeypatch):
    """(3.13) 'printed' as its corrected form agrees with RNEA: the set changed."""
    eq = _by_id("(3.13)")
    assert eq.corrected_form is not None
    _replaced(monkeypatch, "(3.13)", eq.corrected_form)
    misprints, kept = _verdicts(example3a, model_path)
    assert not misprints.passed and misprints.value == 1.0
    assert "(3.13) now agrees" in misprints.detail and "transcription" in misprints.detail
    # What the harness stands by still agrees: only the set of misprints is wrong.
    assert kept.passed, kept.detail


def test_a_correct_equation_given_a_wrong_term_fails(example3a, model_path, monkeypatch):
    """(3.12) with sin for cos in its first term: a new disagreement.

    (Its second term, in F2x, would not do: on Example 3A's vertical path a2x = 0.)
    """

    def wrong(p: printed_equations.PointMasses) -> np.ndarray:
        l2 = p.arm.l2
        return l2 * p.s12 * p.F2[:, 1] - l2 * p.s12 * p.F2[:, 0]

    _replaced(monkeypatch, "(3.12)", wrong)
    misprints, kept = _verdicts(example3a, model_path)
    assert not misprints.passed and misprints.value == 1.0
    assert "(3.12) now disagrees" in misprints.detail
    assert "not the book's point-mass arm" not in misprints.detail
    assert not kept.passed and "(3.12) (as printed" in kept.detail


@pytest.mark.parametrize("eq_id", ["(3.14)", "(3.21)"])
def test_a_slip_in_a_closed_form_transcription_fails(example3a, model_path, monkeypatch, eq_id):
    """The gravity term's g taken as 9.81: a slip of 0.01 m/s^2 in one term."""
    original = _by_id(eq_id).forms[0]

    def slipped(p: printed_equations.PointMasses) -> np.ndarray:
        arm = dataclasses.replace(p.arm, g=p.arm.g + 0.01)
        gravity = arm.m2 * 0.01 * arm.l2 * p.c12
        if eq_id == "(3.21)":
            gravity = gravity + (arm.m1 + arm.m2) * 0.01 * arm.l1 * p.c1
        return original(p) + gravity

    _replaced(monkeypatch, eq_id, slipped)
    misprints, kept = _verdicts(example3a, model_path)
    assert not misprints.passed and f"{eq_id} now disagrees" in misprints.detail
    assert not kept.passed and eq_id in kept.detail


def test_the_cli_fails_on_a_changed_transcription(tmp_path, monkeypatch, capsys) -> None:
    eq = _by_id("(3.19)")
    assert eq.corrected_form is not None
    _replaced(monkeypatch, "(3.19)", eq.corrected_form)
    assert main(["example3a", "--out", str(tmp_path), "--no-report"]) == 1
    printed = capsys.readouterr().out
    assert CheckId.BOOK_EQUATIONS_MISPRINTS.value in printed


def test_closed_forms_are_transcribed_apart_from_closed_form() -> None:
    """printed_equations imports nothing of closed_form: the two routes are independent."""
    tree = ast.parse(inspect.getsource(printed_equations))
    imported = {
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom | ast.Import)
        for alias in node.names
    } | {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert not any("closed_form" in str(name) for name in imported), imported


def test_closed_form_transcriptions_equal_closed_form(book_arm, assert_close) -> None:
    """Two independent transcriptions of (3.14)/(3.21) agree at random states to round-off."""
    rng = np.random.default_rng(7)
    theta = rng.uniform(-np.pi, np.pi, (200, 2))
    omega = rng.uniform(-3, 3, (200, 2))
    alpha = rng.uniform(-10, 10, (200, 2))
    p = printed_equations.point_masses(theta, omega, alpha, book_arm)
    tau = closed_form.torques(theta, omega, alpha, book_arm).total
    # Terms up to ~400 N*m at these rates; a few dozen float64 operations each.
    assert_close(_by_id("(3.14)").forms[0](p), tau[:, 1], atol=1e-11, rtol=0, msg="(3.14)")
    assert_close(_by_id("(3.21)").forms[0](p), tau[:, 0], atol=1e-11, rtol=0, msg="(3.21)")


def test_a_wrong_model_is_named_as_the_culprit(mutant_results) -> None:
    """Every form of a torque disagrees when the model is not the book's arm: the detail
    says so. (3.18), tau1 - tau2, still agrees: I2 (alpha1 + alpha2) is in both torques."""
    results = mutant_results(('mass="4.535" diaginertia="1e-12 1e-12 1e-12"',
                              'mass="4.535" diaginertia="1e-4 1e-4 1e-4"'))  # fmt: skip
    misprints = find(results.checks, CheckId.BOOK_EQUATIONS_MISPRINTS)
    assert not misprints.passed and misprints.value == 7.0
    assert "not the book's point-mass arm" in misprints.detail
    assert "(3.18)" not in misprints.detail
    kept = find(results.checks, CheckId.BOOK_EQUATIONS)
    assert not kept.passed and "not the book's point-mass arm" in kept.detail


@pytest.mark.parametrize(("offset", "agrees"), [(0.5, True), (2.0, False)])
def test_just_inside_the_bound_agrees_and_just_outside_not(
    example3a, example3a_results, model_path, monkeypatch, offset: float, agrees: bool
) -> None:
    """(3.10) moved by 0.5 or 2 times the equations' bound on Example 3A (1.3e-9 N*m)."""
    original = _by_id("(3.10)").forms[0]
    shift = offset * find(example3a_results.checks, CheckId.BOOK_EQUATIONS).tolerance
    _replaced(monkeypatch, "(3.10)", lambda p: original(p) + shift)
    misprints, kept = _verdicts(example3a, model_path)
    assert misprints.passed is agrees and kept.passed is agrees, (misprints.detail, kept.detail)
