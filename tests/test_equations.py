"""The book's printed (3.10)-(3.21) against RNEA: which are misprinted, and that the
corrections agree; the accelerations (1.4), (1.7) derived from the forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from validate.arm import closed_form, kinematics
from validate.checks import equations, tolerances_terms, torques
from validate.checks.check import CheckId, find
from validate.engines import mujoco_arm, pinocchio_model
from validate.task import plan, trajectory

MISPRINTED = {"(3.13)", "(3.19)", "(3.20)"}


@pytest.fixture(scope="module")
def motion(example3a, book_arm):
    path = example3a.path
    t = plan.step_grid(path, 0.01)
    return trajectory.sample(path, book_arm, elbow="pos", t=t)


@pytest.fixture(scope="module")
def tol(motion, book_arm):
    """The bound at the scale of the book's torques and their parts on these states."""
    parts = closed_form.torques(motion.theta, motion.omega, motion.alpha, book_arm)
    return tolerances_terms.equations_tolerance(torques.parts_scale(parts))


@pytest.fixture(scope="module")
def evaluated(motion, book_arm, model_path, tol):
    model = pinocchio_model.from_mujoco(mujoco_arm.load(model_path))
    tau = pinocchio_model.rnea(model, motion.theta, motion.omega, motion.alpha)
    return equations.evaluate(motion.theta, motion.omega, motion.alpha, book_arm, tau_rnea=tau,
                              tolerance=tol.value)  # fmt: skip


def test_every_equation_of_the_second_route_is_evaluated(evaluated) -> None:
    ids = [r.id for r in evaluated]
    assert ids == ["(3.10)", "(3.12)", "(3.13)", "(3.14)", "(3.15)", "(3.16)", "(3.17)",
                   "(3.18)", "(3.19)", "(3.20)", "(3.21)"]  # fmt: skip


def test_misprints_are_found_by_evaluation(evaluated, tol) -> None:
    """As printed, (3.13), (3.19) and (3.20) disagree with RNEA by ~10 N*m; the rest agree."""
    # Consistent means max_deviation <= the tolerance `evaluated` was given.
    wrong = {r.id for r in evaluated if not r.consistent}
    assert wrong == MISPRINTED
    for r in evaluated:
        if r.consistent:
            assert r.corrected is None, f"{r.id} is consistent but carries a correction"
        else:
            assert r.max_deviation > 1.0, f"{r.id} off by only {r.max_deviation}"
            assert r.corrected_max_deviation is not None
            assert r.corrected_max_deviation <= tol.value, r.id


def test_printed_text_is_kept_with_its_misprints() -> None:
    by_id = {e.id: e for e in equations.EQUATIONS}
    assert by_id["(3.13)"].printed.count("a_{2v}") == 2
    assert r"\ell_1 c_1 (F_{1x} + F_{2x})" in by_id["(3.19)"].printed
    assert r"\ell_1 s_1 (F_{1x} + F_{2x})" in by_id["(3.19)"].corrected
    assert r"\ell_1 c_1 \left[ m_1 a_{1x}" in by_id["(3.20)"].printed
    assert "a_{2y}" in by_id["(3.13)"].reading


def test_accelerations_are_the_second_derivatives_of_fk(motion, book_arm, assert_close) -> None:
    """The derived (1.7) and (1.4) against central differences of the elbow and tip paths."""
    rng = np.random.default_rng(3)
    theta0 = rng.uniform(-np.pi, np.pi, (50, 2))
    omega = rng.uniform(-2, 2, (50, 2))
    alpha = rng.uniform(-5, 5, (50, 2))
    h = 1e-4

    def at(s):
        return kinematics.forward(theta0 + omega * s + 0.5 * alpha * s * s, book_arm)

    (e_m, t_m), (e_0, t_0), (e_p, t_p) = at(-h), at(0.0), at(h)
    p = equations.point_masses(theta0, omega, alpha, book_arm)
    # Central differences: truncation h^2 |x''''| ~ 1e-8 * 1e2, round-off eps / h^2 ~ 2e-8.
    assert_close(p.a1, (e_p - 2 * e_0 + e_m) / h**2, atol=1e-5, rtol=0, msg="(1.7) elbow")
    assert_close(p.a2, (t_p - 2 * t_0 + t_m) / h**2, atol=1e-5, rtol=0, msg="(1.4) tip")
    # On the path, the tip's acceleration is the commanded one.
    q = equations.point_masses(motion.theta, motion.omega, motion.alpha, book_arm)
    assert_close(q.a2, motion.path.a, atol=1e-13, rtol=0, msg="(1.4) = the path's a")


def test_an_uncorrected_misprint_fails_the_check(evaluated, tol) -> None:
    """Without its corrected form, a misprinted equation makes the check fail."""
    stripped = tuple(
        r if r.id != "(3.19)" else equations.EquationResult(**{**r.__dict__,
                                                                "corrected": None,
                                                                "corrected_max_deviation": None})
        for r in evaluated
    )  # fmt: skip
    good, bad = equations.kept_forms_of(evaluated, tol), equations.kept_forms_of(stripped, tol)
    assert good.passed and not bad.passed
    assert "no corrected form for (3.19)" in bad.detail


def test_example3a_equations_check_and_json(example3a_results) -> None:
    c = find(example3a_results.checks, CheckId.BOOK_EQUATIONS)
    assert c.passed and c.tolerance == example3a_results.equations[0].tolerance, c.detail
    assert c.reason.startswith("1e-09 N*m + 10 x 1000 operations x eps x"), c.reason
    assert "(3.13)" in c.detail and "(3.19)" in c.detail and "(3.20)" in c.detail
    rows = example3a_results.to_dict()["equations"]
    assert {"id", "printed", "consistent", "max_deviation", "corrected", "reading"} <= rows[
        0
    ].keys()
    assert {r["id"] for r in rows if not r["consistent"]} == MISPRINTED


def test_report_shows_the_terms_and_equations(example3a_cli) -> None:
    """The page `python -m validate example3a` wrote."""
    page = (example3a_cli.folder / "example3a.html").read_text("utf-8")
    assert page.count('<tr data-id="(3.') == 11
    for eq in MISPRINTED:
        assert f'<tr data-id="{eq}" class="fail">' in page
    for term in ("mass", "velocity", "gravity", "passive"):
        assert f'data-term="{term}"' in page
    assert 'id="fig-convergence"' in page and 'id="fig-energy"' in page
    assert "a_{2v}" in page  # the printed text, as printed
