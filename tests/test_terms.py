"""Term by term: M, c and G of the book, Pinocchio and MuJoCo; the forward -> inverse round
trip; and wrong models that must fail naming the term they spoil.

The mass matrix, velocity terms and gravity are written out here by Lagrange's equations
for two point masses, so a slip in terms.analytic_terms cannot hide behind the same slip.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from validate.arm import closed_form
from validate.arm.params import Arm
from validate.checks import tolerances_terms
from validate.checks.check import CheckId, find
from validate.engines import mujoco_arm, mujoco_model, pinocchio_model

# Same formula on two code paths: float64 round-off of terms of order 100.
SAME_FORMULA_ATOL = 1e-12
# Across libraries: the MJCF's 1e-12 kg*m^2 pseudo-inertias add 2e-12 to M11 and up to
# 2e-12 * 20 rad/s^2 to a torque at the random states below; round-off ~1e-13.
MASS_ATOL = 3e-12
TORQUE_ATOL = 1e-10


def lagrange_terms(theta, omega, arm: Arm):
    """M, c, G of two point masses, m1 at the elbow and m2 at the tip."""
    l1, l2, m1, m2, g = arm.l1, arm.l2, arm.m1, arm.m2, arm.g
    q1, q2 = theta[:, 0], theta[:, 1]
    w1, w2 = omega[:, 0], omega[:, 1]
    h = m2 * l1 * l2 * np.sin(q2)
    M = np.empty((len(q1), 2, 2))
    M[:, 0, 0] = (m1 + m2) * l1**2 + m2 * l2**2 + 2 * m2 * l1 * l2 * np.cos(q2)
    M[:, 0, 1] = M[:, 1, 0] = m2 * l2**2 + m2 * l1 * l2 * np.cos(q2)
    M[:, 1, 1] = m2 * l2**2
    c = np.stack([-h * (2 * w1 * w2 + w2**2), h * w1**2], axis=1)
    G = np.stack(
        [(m1 + m2) * g * l1 * np.cos(q1) + m2 * g * l2 * np.cos(q1 + q2),
         m2 * g * l2 * np.cos(q1 + q2)], axis=1,
    )  # fmt: skip
    return M, c, G


@pytest.fixture(scope="module")
def pinocchio_arm(model_path, book_arm):
    """The shipped model in Pinocchio, built from MuJoCo's compiled model (its gravity too)."""
    return pinocchio_model.from_mujoco(mujoco_arm.load(model_path))


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(4)
    return (
        rng.uniform(-np.pi, np.pi, (300, 2)),
        rng.uniform(-3.0, 3.0, (300, 2)),
        rng.uniform(-20.0, 20.0, (300, 2)),
    )


def test_book_terms_are_lagrange(states, book_arm, assert_close) -> None:
    theta, omega, _ = states
    book = closed_form.terms(theta, omega, book_arm)
    M, c, G = lagrange_terms(theta, omega, book_arm)
    assert_close(book.mass, M, atol=SAME_FORMULA_ATOL, rtol=0, msg="M from (3.14)/(3.21)")
    assert_close(book.velocity, c, atol=SAME_FORMULA_ATOL, rtol=0, msg="c from (3.14)/(3.21)")
    assert_close(book.gravity, G, atol=SAME_FORMULA_ATOL, rtol=0, msg="G from (3.14)/(3.21)")


def test_book_terms_add_up_to_the_book_torques(states, book_arm, assert_close) -> None:
    theta, omega, alpha = states
    book = closed_form.terms(theta, omega, book_arm)
    total = (book.mass @ alpha[:, :, None])[:, :, 0] + book.velocity + book.gravity
    assert_close(total, closed_form.torques(theta, omega, alpha, book_arm).total,
                 atol=SAME_FORMULA_ATOL, rtol=0, msg="M alpha + c + G = (3.14)/(3.21)")  # fmt: skip


def test_pinocchio_terms_are_its_own_rnea(states, pinocchio_arm, assert_close) -> None:
    """Identities between Pinocchio's algorithms: nle = rnea(q, v, 0), G = rnea(q, 0, 0),
    M qdd + nle = rnea(q, v, qdd), and crba's M symmetric."""
    theta, omega, alpha = states
    model = pinocchio_arm
    data = model.createData()
    got = pinocchio_model.dynamics_terms(model, theta, omega)
    zero = np.zeros(2)
    for k in range(0, len(theta), 10):
        q, v, a = theta[k], omega[k], alpha[k]
        rnea_g = pin.rnea(model, data, q, zero, zero)
        rnea_v = pin.rnea(model, data, q, v, zero)
        assert_close(got.gravity[k], rnea_g, atol=SAME_FORMULA_ATOL, rtol=0, msg="G = rnea(q,0,0)")
        assert_close(got.velocity[k] + got.gravity[k], rnea_v, atol=SAME_FORMULA_ATOL, rtol=0,
                     msg="c + G = rnea(q, v, 0)")  # fmt: skip
        assert_close(got.mass[k] @ a + rnea_v, pin.rnea(model, data, q, v, a),
                     atol=SAME_FORMULA_ATOL, rtol=0, msg="M a + nle = rnea(q, v, a)")  # fmt: skip
    assert np.array_equal(got.mass, got.mass.transpose(0, 2, 1)), "M is not symmetric"


def test_mujoco_terms_are_its_own_bias(states, model_path, assert_close) -> None:
    """qfrc_bias at (q, v) is the velocity terms plus gravity; M a + bias = mj_inverse."""
    theta, omega, alpha = states
    model = mujoco_arm.load(model_path)
    got, passive = mujoco_model.dynamics_terms(model, theta, omega)
    tau = mujoco_model.inverse(model, theta, omega, alpha).tau
    total = (got.mass @ alpha[:, :, None])[:, :, 0] + got.velocity + got.gravity
    assert_close(total, tau, atol=SAME_FORMULA_ATOL, rtol=0, msg="M a + c + G = mj_inverse")
    assert_close(passive, 0.0, atol=0, rtol=0, msg="the shipped arm has no passive forces")
    assert np.array_equal(got.mass, got.mass.transpose(0, 2, 1)), "M is not symmetric"


@pytest.mark.parametrize("engine", ["Pinocchio", "MuJoCo"])
def test_engine_terms_equal_the_book(states, engine, model_path, pinocchio_arm, book_arm,
                                     assert_close) -> None:  # fmt: skip
    theta, omega, _ = states
    if engine == "MuJoCo":
        got, _ = mujoco_model.dynamics_terms(mujoco_arm.load(model_path), theta, omega)
    else:
        got = pinocchio_model.dynamics_terms(pinocchio_arm, theta, omega)
    M, c, G = lagrange_terms(theta, omega, book_arm)
    assert_close(got.mass, M, atol=MASS_ATOL, rtol=0, msg=f"{engine} M")
    assert_close(got.velocity, c, atol=TORQUE_ATOL, rtol=0, msg=f"{engine} c")
    assert_close(got.gravity, G, atol=TORQUE_ATOL, rtol=0, msg=f"{engine} G")


def test_round_trip_is_exact_to_round_off(states, model_path, assert_close) -> None:
    theta, omega, alpha = states
    model = mujoco_arm.load(model_path)
    tau = mujoco_model.inverse(model, theta, omega, alpha).tau
    trip = mujoco_model.round_trip(model, theta, omega, tau)
    # cond(M) up to ~1e2 at these states times eps times |tau| up to ~3e2 N*m.
    assert_close(trip.qfrc_inverse, tau, atol=1e-11, rtol=0, msg="inverse(forward(tau)) = tau")
    assert_close(trip.qacc, alpha, atol=1e-11, rtol=0, msg="forward(inverse(alpha)) = alpha")
    assert_close(trip.qfrc_actuator, tau, atol=0, rtol=0, msg="gear-1 motors apply ctrl")


# Each check and its bound, from the scales the comparison carries.
TERM_CHECKS = [
    (CheckId.TERM_MASS, lambda r: tolerances_terms.term_mass_tolerance(r.mass_scale)),
    (CheckId.TERM_VELOCITY, lambda r: tolerances_terms.term_torque_tolerance(r.torque_scale)),
    (CheckId.TERM_GRAVITY, lambda r: tolerances_terms.term_torque_tolerance(r.torque_scale)),
    (CheckId.TERM_PASSIVE, lambda r: tolerances_terms.passive_tolerance(r.torque_scale)),
    (
        CheckId.ROUND_TRIP,
        lambda r: tolerances_terms.round_trip_tolerance(r.torque_scale, r.condition),
    ),
]


@pytest.mark.parametrize(("name", "bound"), TERM_CHECKS, ids=[str(n) for n, _ in TERM_CHECKS])
def test_example3a_term_checks_pass(example3a_results, name, bound) -> None:
    c = find(example3a_results.checks, name)
    tol = bound(example3a_results.terms)
    assert (c.tolerance, c.unit, c.reason) == (tol.value, tol.unit, tol.reason)
    assert c.passed, f"{name}: {c.value} > {c.tolerance}; {c.detail}"


def test_example3a_terms_json(example3a_results) -> None:
    doc = example3a_results.to_dict()["terms"]
    assert doc["n_states"] == 1002
    seen = {(g["term"], g["engine"]) for g in doc["gaps"]}
    assert seen == {
        (t, e) for t in ("mass", "velocity", "gravity") for e in ("Pinocchio", "MuJoCo")
    } | {("passive", "MuJoCo")}
    # The pseudo-inertias, not zero: two libraries, not one computation twice.
    mass = [g["max_abs"] for g in doc["gaps"] if g["term"] == "mass"]
    assert all(1e-12 < m < 3e-12 for m in mass), mass
    # The scales of the bounds: tau1 peaks at 125 N*m, M11 at (m1 + m2) l1^2 + m2 l2^2 +
    # 2 m2 l1 l2 cos(theta2) < 2.268 + 4 * 4.535 kg*m^2, and M is well conditioned.
    assert 125 < doc["torque_scale_n_m"] < 130
    assert 10 < doc["mass_scale_kg_m2"] < 2.268 + 4 * 4.535
    assert 1 < doc["mass_matrix_condition"] < 100


@pytest.mark.slow
@pytest.mark.parametrize(
    ("replacement", "failing", "named"),
    [
        (('gravity="0 -9.8 0"', 'gravity="0 -9.81 0"'), {CheckId.TERM_GRAVITY},
         "the model's g is 9.81 m/s^2, the scenario's 9.8 m/s^2"),
        (('mass="4.535"', 'mass="4.58035"'),
         {CheckId.TERM_MASS, CheckId.TERM_VELOCITY, CheckId.TERM_GRAVITY},
         "the model's m2 is 4.58035 kg, the scenario's 4.535 kg"),
        (('damping="0"', 'damping="0.05"'), {CheckId.TERM_PASSIVE}, "damping (0.05, 0.05)"),
        (('armature="0"', 'armature="0.01"'), {CheckId.TERM_MASS}, "armature (0.01, 0.01)"),
        (('<motor gear="1"', '<motor gear="2"'), {CheckId.ROUND_TRIP}, "gear (2.0, 2.0)"),
    ],
    ids=["g=9.81", "m2+1%", "damping", "armature", "gear2"],
)  # fmt: skip
def test_wrong_model_fails_the_term_it_spoils(mutant_results, replacement, failing, named):
    results = mutant_results(replacement)
    term_names = {n for n, _ in TERM_CHECKS}
    failed = {c.name for c in results.checks if not c.passed} & term_names
    assert failed == failing
    for name in failing:
        assert named in find(results.checks, name).detail, find(results.checks, name).detail


def test_wrong_g_names_the_gravity_term_by_how_much(mutant_results, book_arm, assert_close):
    """The issue's example: 'gravity term differs by ... N*m: the model's g is 9.81, ...'."""
    results = mutant_results(('gravity="0 -9.8 0"', 'gravity="0 -9.81 0"'))
    c = find(results.checks, CheckId.TERM_GRAVITY)
    assert not c.passed
    # The gap is 0.01 m/s^2 times the largest gravity lever arm of the path.
    theta = results.series.theta
    _, _, lever = lagrange_terms(theta, 0 * theta, dataclasses.replace(book_arm, g=0.01))
    assert_close(c.value, np.abs(lever).max(), atol=1e-12, rtol=0, msg="0.01 m/s^2 x lever")
    assert c.detail.startswith(f"gravity term differs by {c.value:.3g} N*m ("), c.detail
