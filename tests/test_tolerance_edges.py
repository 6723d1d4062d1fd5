"""Every tolerance at its edge: just inside passes, just outside fails.

Each check function is called with synthetic values at 0.99 and 1.01 of its bound (or
the order at expected +- 0.149 and +- 0.151). The bounds are written out here from the
formulas docs/checks.md states, with the constants typed again, not read from
:mod:`validate.checks.tolerances`: a loosened or tightened constant (a 1000x energy
tolerance, a continuous-time bound in metres grown tenfold, an order check that catches
only one side) moves the edge and fails these tests.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from validate.arm import closed_form
from validate.arm.params import Arm
from validate.checks import (
    audit,
    convergence,
    energy,
    equations,
    terms,
    tolerances,
    tolerances_effect,
    tolerances_terms,
    torques,
    tracking,
    verification,
    warnings,
)
from validate.checks.check import CheckId, find
from validate.checks.terms import TermGap, TermsComparison
from validate.checks.tracking import Tracking, TrackingError
from validate.checks.verification import Refinement
from validate.engines import mujoco_arm, mujoco_effects, pinocchio_model
from validate.task import plan, scenario, trajectory

EPS = 2.220446049250313e-16  # float64 machine epsilon
INSIDE, OUTSIDE = 0.99, 1.01
# Torque scales [N*m] from a gram arm to the 1e6 kg one: the same verdict at each.
SCALES = (1e-3, 1.0, 125.0, 5.5e7)


def dynamics_roundoff(scale: float, condition: float = 1.0) -> float:
    """Ten times 1000 operations of eps, times cond(M), times the scale."""
    return 10 * 1000 * EPS * condition * scale


def torque_bound(scale: float) -> float:
    return 1e-9 + dynamics_roundoff(scale)


@pytest.fixture(scope="module")
def facts(model_path):
    return mujoco_arm.facts(mujoco_arm.load(model_path))


# --- the model audit ---------------------------------------------------------------------


@pytest.mark.parametrize("m1", [2.268, 1e6])
def test_arm_parameters_at_1e12_relative(book_arm, m1) -> None:
    base = dataclasses.replace(book_arm, m1=m1)
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        model = dataclasses.replace(base, m1=m1 * (1 + factor * 1e-12))
        c = audit.audit_parameters(model, base)
        assert c.passed is passes, (factor, c.value, c.tolerance)


def test_assumptions_allow_no_violation(facts) -> None:
    inert = audit.TaskEffects(
        settings=dict.fromkeys(mujoco_effects.SETTINGS, 0.0),
        actuator=0.0,
        tolerance=tolerances_effect.effect_tolerance(125.0),
    )
    assert audit.audit_assumptions(facts, inert).passed
    damped = dataclasses.replace(inert, settings={**inert.settings, "damping": 1e-6})
    broken = audit.audit_assumptions(dataclasses.replace(facts, damping=(0.05, 0.0)), damped)
    assert (broken.value, broken.passed) == (1.0, False)
    assert "no joint damping" in broken.detail and "adds up to 1e-06 N*m" in broken.detail


@pytest.mark.parametrize(("share", "passes"), [(0.9, True), (1.1, False)])
def test_a_setting_is_inert_up_to_its_tolerance(facts, share, passes) -> None:
    tol = tolerances_effect.effect_tolerance(125.0)
    effects = audit.TaskEffects(
        settings={**dict.fromkeys(mujoco_effects.SETTINGS, 0.0), "limits": share * tol.value},
        actuator=0.0,
        tolerance=tol,
    )
    assert audit.audit_assumptions(facts, effects).passed is passes


def test_warnings_allow_none() -> None:
    assert warnings.mujoco_warnings(()).passed
    assert not warnings.mujoco_warnings(("mjWARN_BADQACC (1)",)).passed


# --- torques -----------------------------------------------------------------------------


@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("name", ["RNEA", "mj_inverse"])
def test_torque_agreement_at_its_bound(scale, name) -> None:
    t = np.linspace(0.0, 1.0, 5)
    reference = np.full((5, 2), scale)
    tol = tolerances.torque_tolerance(scale)
    assert tol.value == pytest.approx(torque_bound(scale), rel=1e-12)
    assert f"{scale:.4g} N*m" in tol.reason and "measured" not in tol.reason
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        other = reference.copy()
        other[3, 1] -= factor * torque_bound(scale)
        c = torques.torque_agreement(name, reference, other, t, tol=tol)
        assert c.passed is passes, (scale, factor, c.value, c.tolerance)


def test_torque_scale_is_the_largest_part(book_arm) -> None:
    """Parts can exceed their sum (inertia against gravity): the round-off is theirs."""
    theta = np.array([[0.3, 1.2], [-0.5, 0.4]])
    omega = np.array([[1.0, -2.0], [0.5, 0.0]])
    alpha = np.array([[-9.0, 3.0], [2.0, 1.0]])
    parts = closed_form.torques(theta, omega, alpha, book_arm)
    arrays = (parts.accelerating, parts.centrifugal, parts.coriolis, parts.gravitational)
    assert torques.parts_scale(parts) == max(np.abs(x).max() for x in (parts.total, *arrays))


# --- terms -------------------------------------------------------------------------------

TERM_ENTRY = {"mass": "M11", "velocity": "tau1", "gravity": "tau2", "passive": "tau1"}


def _comparison(gaps: dict[str, float], *, scale: float, round_trip: float = 0.0):
    engine_gaps = [
        TermGap(term, engine, gaps.get(term, 0.0), TERM_ENTRY[term], 0.5)
        for term in ("mass", "velocity", "gravity")
        for engine in ("Pinocchio", "MuJoCo")
    ]
    passive = TermGap("passive", "MuJoCo", gaps.get("passive", 0.0), "tau1", 0.5)
    return TermsComparison(
        gaps=(*engine_gaps, passive),
        n_states=10,
        round_trip=round_trip,
        round_trip_qacc=0.0,
        actuator_gap=0.0,
        torque_scale=scale,
        mass_scale=scale / 10,
        condition=20.0,
    )


TERM_IDS = {
    "mass": CheckId.TERM_MASS,
    "velocity": CheckId.TERM_VELOCITY,
    "gravity": CheckId.TERM_GRAVITY,
    "passive": CheckId.TERM_PASSIVE,
}


@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("term", list(TERM_IDS))
def test_term_at_its_bound(facts, book_arm, scale, term) -> None:
    """M at 1e-10 kg*m^2 + round-off of its largest entry; c, G and the passive forces at
    the torque bound of the largest torque term."""
    bound = 1e-10 + dynamics_roundoff(scale / 10) if term == "mass" else torque_bound(scale)
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        found = terms.checks_of(_comparison({term: factor * bound}, scale=scale), facts, book_arm)
        assert all(c.passed for c in found if c.name != TERM_IDS[term])
        c = find(found, TERM_IDS[term])
        assert c.passed is passes, (term, scale, factor, c.value, c.tolerance)


@pytest.mark.parametrize("scale", SCALES)
def test_round_trip_at_its_bound(facts, book_arm, scale) -> None:
    """1e-9 N*m + round-off of the torques amplified by cond(M) = 20."""
    bound = 1e-9 + dynamics_roundoff(scale, 20.0)
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        comparison = _comparison({}, scale=scale, round_trip=factor * bound)
        c = find(terms.checks_of(comparison, facts, book_arm), CheckId.ROUND_TRIP)
        assert c.passed is passes, (scale, factor, c.value, c.tolerance)
        assert "cond(M) 20" in c.reason, c.reason


# --- the printed equations ---------------------------------------------------------------


@pytest.mark.parametrize("masses", [(2.268, 4.535), (1e6, 2e6)])
def test_equations_at_their_bound(example3a, masses, model_path) -> None:
    """RNEA's tau1 moved by 0.99 and 1.01 of the bound: every kept form deviates by it."""
    arm = Arm(l1=1.0, l2=1.0, m1=masses[0], m2=masses[1], g=9.8)
    s = trajectory.sample(example3a.path, arm, elbow="pos", t=plan.step_grid(example3a.path, 0.01))
    parts = closed_form.torques(s.theta, s.omega, s.alpha, arm)
    tol = tolerances_terms.equations_tolerance(torques.parts_scale(parts))
    assert tol.value == pytest.approx(torque_bound(torques.parts_scale(parts)), rel=1e-12)
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        tau = parts.total.copy()
        tau[:, 0] += factor * tol.value
        found = equations.evaluate(s.theta, s.omega, s.alpha, arm, tau_rnea=tau,
                                   tolerance=tol.value)  # fmt: skip
        c = equations.kept_forms_of(found, tol)
        assert c.passed is passes, (masses, factor, c.value, c.tolerance)


def test_rnea_is_what_the_equations_bound_holds(example3a, book_arm, model_path) -> None:
    """Not only synthetic: RNEA of the shipped model (with its pseudo-inertias) passes."""
    s = trajectory.sample(example3a.path, book_arm, elbow="pos",
                          t=plan.step_grid(example3a.path, 0.01))  # fmt: skip
    model = pinocchio_model.from_mujoco(mujoco_arm.load(model_path))
    tau = pinocchio_model.rnea(model, s.theta, s.omega, s.alpha)
    tol = tolerances_terms.equations_tolerance(
        torques.parts_scale(closed_form.torques(s.theta, s.omega, s.alpha, book_arm))
    )
    found = equations.evaluate(s.theta, s.omega, s.alpha, book_arm, tau_rnea=tau,
                               tolerance=tol.value)  # fmt: skip
    assert equations.kept_forms_of(found, tol).passed


# --- tracking ----------------------------------------------------------------------------


def _tracking_error(error: float) -> TrackingError:
    refinement = Refinement("end-effector error", "m", (1e-3, 5e-4, 2.5e-4),
                            (error, error / 4, error / 16), 2, 2.0, 0.0, 1e-15,
                            (0.75 * error, 0.1875 * error))  # fmt: skip
    summary = Tracking(error, error / 2, error, error / 2, error, refinement)
    norm = np.array([0.0, error])
    return TrackingError(summary, norm, 0 * norm, norm, 1.0)


@pytest.mark.parametrize("declared", [None, 3e-7, 2e-6])
@pytest.mark.parametrize("name", ["example3a", "long-diagonal"])
def test_tracking_at_what_the_user_accepts(name, declared) -> None:
    """The declared tracking_tolerance, or 1e-6 m per metre of path."""
    sc = dataclasses.replace(scenario.load_named(name), tracking_tolerance=declared)
    bound = declared if declared is not None else 1e-6 * math.dist(sc.start, sc.end)
    tol = tracking.tracking_tolerance(sc)
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        for vanishes in (True, False):
            c = tracking.tracking(_tracking_error(factor * bound), sc, tol=tol, vanishes=vanishes)
            assert c.passed is passes, (name, declared, factor, c.value, c.tolerance)


# --- solution verification ---------------------------------------------------------------


def _refinement(*, observed: float, expected: int = 2, error: float = 1e-6,
                extrapolated: float = 0.0, floor: float = 1e-15) -> Refinement:  # fmt: skip
    return Refinement("end-effector error", "m", (1e-3, 5e-4, 2.5e-4),
                      (error, error / 4, error / 16), expected, observed, extrapolated,
                      floor, (0.75 * error, 0.1875 * error))  # fmt: skip


@pytest.mark.parametrize("expected", [1, 2, 4])
def test_order_within_0_15_on_both_sides(expected) -> None:
    for offset, passes in ((0.149, True), (-0.149, True), (0.151, False), (-0.151, False)):
        r = _refinement(observed=expected + offset, expected=expected)
        c = verification.order_check(CheckId.TRACKING_ORDER, r)
        assert c.passed is passes, (expected, offset, c.value)


@pytest.mark.parametrize("expected", [1, 2, 4])
def test_convergence_order_within_0_15_on_both_sides(expected) -> None:
    for offset, passes in ((0.149, True), (-0.149, True), (0.151, False), (-0.151, False)):
        c = convergence.convergence_order("a variant", expected + offset, expected, detail="")
        assert c.passed is passes, (expected, offset, c.value)


@pytest.mark.parametrize("error", [1e-9, 1e-6, 1e-2])
def test_extrapolation_leaves_at_most_a_tenth(error) -> None:
    """Above the round-off floor, a tenth of the error at dt may remain."""
    for share, passes in ((0.099, True), (0.101, False)):
        r = _refinement(observed=2.0, error=error, extrapolated=share * error, floor=1e-20)
        c = verification.vanishes_check(CheckId.TRACKING_VANISHES, r)
        assert c.passed is passes, (error, share, c.value, c.tolerance)


def test_extrapolation_at_the_round_off_floor() -> None:
    """Below it, what remains is judged against the floor: 10 N eps X."""
    floor = tolerances.roundoff_floor(1.5, 4000)
    assert floor == pytest.approx(10 * 4000 * EPS * 1.5, rel=1e-12)
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        r = _refinement(observed=math.nan, error=1e-14, extrapolated=factor * floor, floor=floor)
        c = verification.vanishes_check(CheckId.TRACKING_VANISHES, r)
        assert c.passed is passes, (factor, c.value, c.tolerance)


# --- energy ------------------------------------------------------------------------------


@pytest.mark.parametrize("work", [1e-3, 62.0, 2.7e7])
def test_energy_balance_at_a_millionth_of_the_work(work) -> None:
    """1e-6 max|W| plus the round-off floor 10 N eps max|W| of the N steps."""
    n = 1000
    t = np.linspace(0.0, 1.0, n + 1)
    w = work * np.sin(0.5 * np.pi * t)
    bound = 1e-6 * work + 10 * n * EPS * work
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        residual = np.zeros_like(t)
        residual[-1] = factor * bound
        b = energy.EnergyBalance(t=t, work=w, kinetic=w + residual, potential=0 * t,
                                 mujoco_kinetic=w + residual, mujoco_potential=0 * t)  # fmt: skip
        found = energy.checks_of(b)
        for name in (CheckId.ENERGY_MUJOCO, CheckId.ENERGY_POINT_MASS):
            c = find(found, name)
            assert c.passed is passes, (work, factor, c.value, c.tolerance)


# --- continuous time ---------------------------------------------------------------------


def _study(error_at_1ms: float, unit: float) -> convergence.ConvergenceStudy:
    dts = (0.01, 0.005, 0.0025, 0.001)
    errors = (1e-6, 1e-7, 1e-8, error_at_1ms)
    results = tuple(
        convergence.VariantResult(v, errors, math.nan, (False,) * 4, math.nan, ())
        for v in convergence.VARIANTS
    )
    # The floor only decides the fits, which these checks do not read.
    floor = tolerances.roundoff_floor(1.5, 1000)
    return convergence.ConvergenceStudy(
        dts=dts, results=results, roundoff_floor_m=floor, unit_s=unit
    )


@pytest.mark.parametrize("name", ["example3a", "long-diagonal", "quintic-light"])
def test_continuous_time_at_1e9_per_metre(name) -> None:
    """1e-9 m per metre of path, plus 10 N eps X for the N steps of 1 ms on coordinates up
    to X; a bound grown tenfold (or fixed at 1e-9 m whatever the length) fails here."""
    sc = scenario.load_named(name)
    x = max(abs(v) for v in (*sc.start, *sc.end))
    bound = 1e-9 * math.dist(sc.start, sc.end) + 10 * round(sc.duration / 1e-3) * EPS * x
    for factor, passes in ((INSIDE, True), (OUTSIDE, False)):
        # 1 ms is the study's step nearest 1/1000 of each scenario's unit (0.84 to 1 s).
        study = _study(factor * bound, convergence.time_unit(sc.path, sc.arm))
        c = find(convergence.checks_of(study, sc.path), CheckId.CONTINUOUS_TIME)
        assert c.passed is passes, (name, factor, c.value, c.tolerance)


def test_continuous_time_scales_with_the_path() -> None:
    """A path 100 times as long in the same steps: a bound 100 times as large (but for the
    round-off floor, which scales with the coordinates too)."""
    one = tolerances.continuous_time_tolerance(1.0, 1.5, 1000).value
    hundred = tolerances.continuous_time_tolerance(100.0, 150.0, 1000).value
    assert hundred == pytest.approx(100 * one, rel=1e-12)


def test_crosscheck_tolerance_names_the_default_it_is_or_the_users() -> None:
    one = tolerances.crosscheck_tolerance(1e-9, tolerances.CROSSCHECK_RTOL, 100.0, two_files=False)
    assert one.value == 1e-9 + 1e-9 * 100.0 and one.unit == "N*m"
    assert "two recursive algorithms" in one.reason
    written = tolerances.CROSSCHECK_RTOL_WRITTEN
    two = tolerances.crosscheck_tolerance(1e-9, written, 100.0, two_files=True)
    assert written == 2e-5 and "6 significant digits" in two.reason
    # The two-file default on one file, or any other rtol, is the user's choice.
    for rtol, two_files in ((written, False), (1e-6, False), (1e-6, True)):
        given = tolerances.crosscheck_tolerance(0.0, rtol, 100.0, two_files=two_files)
        assert "the rtol given (--rtol)" in given.reason, (rtol, two_files)
