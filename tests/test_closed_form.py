"""The book's torques (3.14)/(3.21) against an independent derivation and against RNEA.

The test writes Lagrange's equations for two point masses out by hand,
tau = M(theta) alpha + c(theta, omega) + G(theta), so a slip in the harness's
transcription of the book cannot hide behind the same slip here.
"""

from __future__ import annotations

import numpy as np
import pytest

from validate import pipeline
from validate.arm import closed_form
from validate.arm.params import Arm
from validate.engines import mujoco_arm, pinocchio_model

SEED = 1
# Torques reach ~1e2 N*m and both sides are a few dozen float64 operations.
SAME_FORMULA_ATOL = 1e-11
# Across libraries the 1e-12 kg*m^2 pseudo-inertias of the MJCF add up to 3e-12 * |alpha|:
# with |alpha| <= 20 rad/s^2 below, 6e-11 N*m; round-off adds ~1e-13.
RNEA_ATOL = 1e-10


def lagrange_torques(theta, omega, alpha, arm: Arm) -> np.ndarray:
    """tau = M alpha + c + G for point masses m1 at the elbow and m2 at the tip."""
    l1, l2, m1, m2, g = arm.l1, arm.l2, arm.m1, arm.m2, arm.g
    q1, q2 = theta[:, 0], theta[:, 1]
    w1, w2 = omega[:, 0], omega[:, 1]
    h = m2 * l1 * l2 * np.sin(q2)
    M11 = (m1 + m2) * l1**2 + m2 * l2**2 + 2 * m2 * l1 * l2 * np.cos(q2)
    M12 = m2 * l2**2 + m2 * l1 * l2 * np.cos(q2)
    M22 = m2 * l2**2 * np.ones_like(q2)
    c1 = -h * (2 * w1 * w2 + w2**2)
    c2 = h * w1**2
    G1 = (m1 + m2) * g * l1 * np.cos(q1) + m2 * g * l2 * np.cos(q1 + q2)
    G2 = m2 * g * l2 * np.cos(q1 + q2)
    tau1 = M11 * alpha[:, 0] + M12 * alpha[:, 1] + c1 + G1
    tau2 = M12 * alpha[:, 0] + M22 * alpha[:, 1] + c2 + G2
    return np.stack([tau1, tau2], axis=1)


def random_states(n: int, seed: int = SEED):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (n, 2)),
        rng.uniform(-3.0, 3.0, (n, 2)),
        rng.uniform(-20.0, 20.0, (n, 2)),
    )


def test_book_torques_equal_lagrange_at_random_states(book_arm, assert_close) -> None:
    theta, omega, alpha = random_states(2000)
    tau = closed_form.torques(theta, omega, alpha, book_arm).total
    assert_close(tau, lagrange_torques(theta, omega, alpha, book_arm), atol=SAME_FORMULA_ATOL,
                 rtol=0, msg="(3.14)/(3.21) vs Lagrange")  # fmt: skip


def test_named_parts_are_the_book_terms(book_arm, assert_close) -> None:
    """Each part isolates its physics: zero motion leaves gravity, zero g leaves the rest."""
    theta, omega, alpha = random_states(100)
    still = closed_form.torques(theta, 0 * omega, 0 * alpha, book_arm)
    assert_close(still.total, still.gravitational, atol=0, rtol=0, msg="at rest: gravity only")
    parts = closed_form.torques(theta, omega, 0 * alpha, book_arm)
    assert_close(parts.accelerating, 0.0, atol=0, rtol=0, msg="alpha = 0: no accelerating part")
    assert_close(parts.coriolis[:, 1], 0.0, atol=0, rtol=0, msg="(3.14) has no Coriolis term")
    # Coriolis is the omega1*omega2 term: it vanishes when either rate does.
    one_rate = closed_form.torques(theta, omega * [1, 0], alpha, book_arm)
    assert_close(one_rate.coriolis, 0.0, atol=0, rtol=0, msg="omega2 = 0: no Coriolis part")


@pytest.mark.parametrize("seed", [SEED, SEED + 1])
def test_book_torques_equal_rnea_at_random_states(seed, book_arm, model_path, assert_close):
    theta, omega, alpha = random_states(1000, seed)
    model = pinocchio_model.from_mujoco(mujoco_arm.load(model_path))
    assert_close(closed_form.torques(theta, omega, alpha, book_arm).total,
                 pinocchio_model.rnea(model, theta, omega, alpha), atol=RNEA_ATOL, rtol=0,
                 msg="(3.14)/(3.21) vs Pinocchio RNEA")  # fmt: skip


def _book_state(x: float, y: float, ay: float):
    """Joint state at rest at tip (x, y) with tip acceleration (0, ay), derived here."""
    c2 = (x * x + y * y - 2.0) / 2.0  # l1 = l2 = 1
    theta2 = np.arccos(c2)
    theta1 = np.arctan2(y, x) - np.arctan2(np.sin(theta2), 1.0 + c2)
    s1, c1 = np.sin(theta1), np.cos(theta1)
    s12, c12 = np.sin(theta1 + theta2), np.cos(theta1 + theta2)
    J = np.array([[-s1 - s12, -s12], [c1 + c12, c12]])
    alpha = np.linalg.solve(J, [0.0, ay])  # at rest: a = J alpha
    return np.array([[theta1, theta2]]), np.zeros((1, 2)), alpha[None]


@pytest.mark.parametrize(
    ("t", "x", "y", "ay"),
    [(0.0, 1.5, 0.0, 4.0), (1.0, 1.5, 1.0, -4.0)],
    ids=["t=0", "t=1.0"],
)
def test_book_table_torques_at_start_and_end(example3a, book_arm, assert_close, t, x, y, ay):
    """The table's torques at rest at both ends, against Lagrange on a state derived here."""
    rows = pipeline.book_table(example3a.path, book_arm, elbow="pos")
    row = next(r for r in rows if r.t == t)
    theta, omega, alpha = _book_state(x, y, ay)
    expected = lagrange_torques(theta, omega, alpha, book_arm)[0]
    assert_close([row.tau1, row.tau2], expected, atol=SAME_FORMULA_ATOL, rtol=0,
                 msg=f"table torques at t = {t}")  # fmt: skip
    assert_close([row.theta1, row.theta2], theta[0], atol=1e-14, rtol=0, msg=f"angles at t={t}")
    assert_close([row.alpha1, row.alpha2], alpha[0], atol=1e-13, rtol=0, msg=f"alpha at t={t}")


def test_book_table_has_both_sides_of_the_switch(example3a, book_arm) -> None:
    rows = pipeline.book_table(example3a.path, book_arm, elbow="pos")
    assert [r.t for r in rows] == [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    left, right = (r for r in rows if r.t == 0.5)
    assert (left.side, right.side) == ("left", "right")
    # Position and rates are continuous at the switch; accelerations and torques jump.
    assert (left.y, left.theta1, left.omega1) == (right.y, right.theta1, right.omega1)
    assert left.alpha1 > 0 > right.alpha1
    assert left.tau1 - right.tau1 > 50.0
