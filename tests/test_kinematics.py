"""Kinematics: IK o FK round trips, the Jacobian against finite differences, (2.13)/(2.14)
against differentiated IK, and the refusals of infeasible targets."""

from __future__ import annotations

import numpy as np
import pytest

from validate.arm import closed_form, kinematics
from validate.arm.params import Arm
from validate.errors import ValidateError
from validate.task import trajectory
from validate.task.path import Profile, StraightLinePath

# Beside the book's arm (the book_arm fixture, l1 = l2 = 1 m): one with unequal links.
UNEQUAL = Arm(l1=1.2, l2=0.7, m1=1.0, m2=2.0, g=9.8)
SEED = 0
# Round trips go through arccos and atan2: error ~ eps / sin(theta2), and the samples keep
# |sin(theta2)| >= sin(0.1).
ROUND_TRIP_ATOL = 1e-12
# Central differences with h = 1e-6: truncation h^2 * |f'''| ~ 1e-12, round-off
# eps / h ~ 1e-10.
FD_STEP = 1e-6
FD_ATOL = 1e-8


def _random_theta(rng: np.random.Generator, n: int, elbow: str) -> np.ndarray:
    theta1 = rng.uniform(-np.pi, np.pi, n)
    theta2 = rng.uniform(0.1, np.pi - 0.1, n) * (1 if elbow == "pos" else -1)
    return np.stack([theta1, theta2], axis=1)


@pytest.mark.parametrize("links", ["equal", "unequal"])
@pytest.mark.parametrize("elbow", ["pos", "neg"])
def test_ik_inverts_fk_on_both_branches(links, elbow, book_arm, assert_close) -> None:
    arm = book_arm if links == "equal" else UNEQUAL
    theta = _random_theta(np.random.default_rng(SEED), 500, elbow)
    _, tip = kinematics.forward(theta, arm)
    back = kinematics.inverse(tip, arm, elbow=elbow)
    # Angles compared on the circle.
    wrapped = np.angle(np.exp(1j * (back - theta)))
    assert_close(wrapped, 0.0, atol=ROUND_TRIP_ATOL, rtol=0, msg=f"IK(FK(theta)) != theta, {elbow}")
    assert np.all(np.sign(back[:, 1]) == (1 if elbow == "pos" else -1))


def test_fk_of_example3a_start(book_arm, assert_close) -> None:
    """At theta = (-41.41 deg, 82.82 deg) the tip is at (1.5, 0), the book's start."""
    theta2 = np.arccos(0.125)
    elbow, tip = kinematics.forward([[-theta2 / 2, theta2]], book_arm)
    assert_close(tip, [[1.5, 0.0]], atol=1e-15, rtol=0, msg="tip at the book's start point")
    assert_close(np.linalg.norm(elbow), 1.0, atol=1e-15, rtol=0, msg="|elbow| = l1")
    assert_close(np.degrees([-theta2 / 2, theta2]), [-41.41, 82.82], atol=5e-3, rtol=0,
                 msg="the book's printed start angles")  # fmt: skip


def test_jacobian_matches_finite_differences(assert_close) -> None:
    rng = np.random.default_rng(SEED)
    theta = _random_theta(rng, 200, "pos")
    J = kinematics.jacobian(theta, UNEQUAL)
    for j in range(2):
        step = np.zeros(2)
        step[j] = FD_STEP
        _, plus = kinematics.forward(theta + step, UNEQUAL)
        _, minus = kinematics.forward(theta - step, UNEQUAL)
        assert_close(J[:, :, j], (plus - minus) / (2 * FD_STEP), atol=FD_ATOL, rtol=0,
                     msg=f"column {j} of the (2.13) Jacobian")  # fmt: skip


def test_rates_and_accelerations_match_differentiated_ik(assert_close) -> None:
    """(2.13) and (2.14) against finite differences of theta(t) along a curved tip motion."""
    arm = UNEQUAL

    def tip(t: np.ndarray) -> np.ndarray:
        return np.stack([1.1 + 0.3 * np.sin(2 * t), 0.4 + 0.2 * np.cos(3 * t)], axis=1)

    def tip_v(t: np.ndarray) -> np.ndarray:
        return np.stack([0.6 * np.cos(2 * t), -0.6 * np.sin(3 * t)], axis=1)

    def tip_a(t: np.ndarray) -> np.ndarray:
        return np.stack([-1.2 * np.sin(2 * t), -1.8 * np.cos(3 * t)], axis=1)

    t = np.linspace(0.0, 2.0, 41)
    h = 1e-4  # second differences: truncation h^2 ~ 1e-8, round-off eps / h^2 ~ 2e-8
    theta = kinematics.inverse(tip(t), arm)
    omega = kinematics.joint_rates(theta, tip_v(t), arm)
    alpha = kinematics.joint_accelerations(theta, omega, tip_a(t), arm)
    plus, minus = kinematics.inverse(tip(t + h), arm), kinematics.inverse(tip(t - h), arm)
    assert_close(omega, (plus - minus) / (2 * h), atol=1e-7, rtol=0, msg="(2.13) vs d theta/dt")
    assert_close(alpha, (plus - 2 * theta + minus) / h**2, atol=1e-6, rtol=0,
                 msg="(2.14) vs d2 theta/dt2")  # fmt: skip


def test_unreachable_target_is_refused_with_time_and_point(book_arm) -> None:
    with pytest.raises(ValidateError, match=r"target \(2\.5, 0\) is outside the workspace "
                       r"\(reach 2 m\) at t = 0\.30 s"):  # fmt: skip
        kinematics.inverse([[1.0, 0.0], [2.5, 0.0]], book_arm, t=[0.0, 0.3])


def test_target_inside_the_inner_radius_is_refused() -> None:
    with pytest.raises(ValidateError, match=r"inner radius 0\.5 m"):
        kinematics.inverse([[0.1, 0.1]], UNEQUAL, t=[0.0])


@pytest.mark.parametrize("radius", [2.0, 2.0 - 1e-4])
def test_path_through_theta2_zero_is_refused(radius: float, book_arm) -> None:
    """At the edge of the workspace theta2 = 0, where (2.13) cannot be inverted."""
    p = [[1.5, 0.0], [radius, 0.0]]
    with pytest.raises(ValidateError, match=r"singularity theta2 = 0 .* t = 1\.00 s"):
        kinematics.inverse(p, book_arm, t=[0.0, 1.0])


def test_shapes_are_checked(book_arm) -> None:
    with pytest.raises(ValueError, match=r"shape \(n, 2\), got \(3,\)"):
        kinematics.jacobian(np.zeros(3), book_arm)


# A segment whose tip crosses the -x axis, where atan2(y, x) wraps from +pi to -pi; its
# point nearest joint 1, (-0.5, 0), has theta2 = 151 deg, clear of the folded singularity.
CROSSING = StraightLinePath(
    start=np.array([-0.5, 0.6]), end=np.array([-0.5, -0.6]), duration=1.0,
    profile=Profile(kind="bang-bang"),
)  # fmt: skip


@pytest.mark.parametrize("elbow", ["pos", "neg"])
def test_theta1_is_continuous_where_the_path_crosses_minus_x(elbow, book_arm, assert_close):
    path = CROSSING
    t = np.linspace(0.0, 1.0, 1001)
    motion = trajectory.sample(path, book_arm, elbow=elbow, t=t)
    wrapped = kinematics.inverse(motion.path.p, book_arm, elbow=elbow)
    # The wrapped IK does jump (the test can fail); the trajectory's theta1 does not. At
    # 1 ms steps omega1 <= 5 rad/s moves theta1 by < 0.01 rad.
    assert np.abs(np.diff(wrapped[:, 0])).max() > np.pi
    assert np.abs(np.diff(motion.theta[:, 0])).max() < 0.01
    # Anchored at the start's IK, shifted by whole turns only, theta2 untouched.
    assert motion.theta[0, 0] == wrapped[0, 0]
    turns = (motion.theta[:, 0] - wrapped[:, 0]) / (2 * np.pi)
    assert_close(turns, np.round(turns), atol=1e-14, rtol=0, msg="whole turns")
    assert set(np.round(turns)) == {0.0, 1.0}
    assert np.array_equal(motion.theta[:, 1], wrapped[:, 1])
    _, tip = kinematics.forward(motion.theta, book_arm)
    assert_close(tip, motion.path.p, atol=ROUND_TRIP_ATOL, rtol=0, msg="FK of the continuous IK")
    # The torques are 2 pi periodic in theta1: the same to round-off of sin(theta1 + 2 pi).
    tau = closed_form.torques(motion.theta, motion.omega, motion.alpha, book_arm).total
    tau_wrapped = closed_form.torques(wrapped, motion.omega, motion.alpha, book_arm).total
    scale = np.abs(tau).max()
    assert_close(tau, tau_wrapped, atol=1e-13 * scale, rtol=0, msg="torques, 2 pi periodic")


def test_theta1_at_a_time_does_not_depend_on_the_grid(book_arm) -> None:
    path = CROSSING
    fine = trajectory.sample(path, book_arm, elbow="pos", t=np.linspace(0.0, 1.0, 101))
    # A grid that starts past the crossing and is too coarse for np.unwrap: the same angles.
    for late in ([0.7, 1.0], [1.0], [0.55, 0.6, 0.95]):
        coarse = trajectory.sample(path, book_arm, elbow="pos", t=late)
        expected = fine.theta[np.round(np.array(late) * 100).astype(int), 0]
        np.testing.assert_allclose(coarse.theta[:, 0], expected, atol=1e-14, rtol=0)


def test_a_path_off_the_minus_x_axis_keeps_the_ik_bit_for_bit(example3a, book_arm) -> None:
    t = np.linspace(0.0, 1.0, 101)
    motion = trajectory.sample(example3a.path, book_arm, elbow="pos", t=t)
    assert np.array_equal(motion.theta, kinematics.inverse(motion.path.p, book_arm, elbow="pos"))
