"""The straight-line path and its motion profiles (bang-bang, trapezoid, quintic): ends,
continuity, derivatives, and the one-sided values at the switches."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from validate.task.path import Profile, StraightLinePath


@pytest.fixture
def path(example3a) -> StraightLinePath:
    return example3a.path


def test_starts_and_ends_at_rest_on_the_points(path, assert_close) -> None:
    s = path.sample([0.0, 1.0], side=[1, -1])
    assert_close(s.p, [[1.5, 0.0], [1.5, 1.0]], atol=1e-15, rtol=0, msg="end points")
    assert_close(s.v, 0.0, atol=1e-15, rtol=0, msg="at rest at both ends")
    assert_close(s.a, [[0.0, 4.0], [0.0, -4.0]], atol=0, rtol=0, msg="+-4 m/s^2")


def test_one_sided_values_at_the_switch(path, assert_close) -> None:
    left, right = path.sample([0.5, 0.5], side=[-1, 1]).a[:, 1]
    assert (left, right) == (4.0, -4.0)
    s = path.sample([0.5, 0.5], side=[-1, 1])
    assert_close(s.p[0], s.p[1], atol=0, rtol=0, msg="position continuous at the switch")
    assert_close(s.v[0], [0.0, 2.0], atol=1e-15, rtol=0, msg="peak speed a T / 2 = 2 m/s")


def test_velocity_and_acceleration_are_derivatives_of_position(path, assert_close) -> None:
    t = np.linspace(0.01, 0.99, 99)
    t = t[np.abs(t - 0.5) > 2e-3]
    h = 1e-5
    s = path.sample(t)
    dp = (path.sample(t + h).p - path.sample(t - h).p) / (2 * h)
    dv = (path.sample(t + h).v - path.sample(t - h).v) / (2 * h)
    assert_close(s.v, dp, atol=1e-9, rtol=0, msg="v = dp/dt")
    assert_close(s.a, dv, atol=1e-8, rtol=0, msg="a = dv/dt")
    assert_close(s.p[:, 0], 1.5, atol=0, rtol=0, msg="the path is the line x = 1.5 m")


# Every profile on a diagonal line of another length and duration.
A, B, T = np.array([0.4, -0.3]), np.array([1.2, 0.9]), 1.5
L = float(np.linalg.norm(B - A))
PROFILES = {
    "bang-bang": Profile("bang-bang"),
    "trapezoid": Profile("trapezoid", accel_time=0.3),
    "quintic": Profile("quintic"),
}
# Central differences with h = 1e-5 on piecewise polynomials: truncation h^2 s'''/6 is
# below 1e-9 here, round-off eps * |s| / h about 1e-11 (positions) -- so 1e-9 m/s on v.
DERIVATIVE_ATOL = 1e-8


def path_of(kind: str) -> StraightLinePath:
    return StraightLinePath(start=A, end=B, duration=T, profile=PROFILES[kind])


@pytest.mark.parametrize("kind", PROFILES)
def test_rest_to_rest_from_start_to_end(kind, assert_close) -> None:
    s = path_of(kind).sample([0.0, T], side=[1, -1])
    assert_close(s.p, [A, B], atol=1e-15, rtol=0, msg=f"{kind}: end points")
    assert_close(s.v, 0.0, atol=1e-15, rtol=0, msg=f"{kind}: at rest at both ends")


@pytest.mark.parametrize("kind", PROFILES)
def test_velocity_and_acceleration_are_derivatives(kind, assert_close) -> None:
    path = path_of(kind)
    t = np.linspace(0.01, T - 0.01, 200)
    t = t[np.all(np.abs(t[:, None] - np.array(path.switch_times or (-1.0,))) > 1e-3, axis=1)]
    h = 1e-5
    s = path.sample(t)
    dp = (path.sample(t + h).p - path.sample(t - h).p) / (2 * h)
    dv = (path.sample(t + h).v - path.sample(t - h).v) / (2 * h)
    assert_close(s.v, dp, atol=DERIVATIVE_ATOL, rtol=0, msg=f"{kind}: v = dp/dt")
    assert_close(s.a, dv, atol=DERIVATIVE_ATOL, rtol=0, msg=f"{kind}: a = dv/dt")
    cross = (s.p - A) @ path.normal
    assert_close(cross, 0.0, atol=1e-15, rtol=0, msg=f"{kind}: on the straight line")


def test_switch_times_and_peak_accelerations(assert_close) -> None:
    assert path_of("bang-bang").switch_times == (T / 2,)
    assert path_of("trapezoid").switch_times == (0.3, T - 0.3)
    assert path_of("quintic").switch_times == ()  # smooth: nothing for the grid to hit
    assert path_of("bang-bang").acceleration == 4 * L / T**2
    assert path_of("trapezoid").acceleration == L / (0.3 * (T - 0.3))
    dense = np.linspace(0, T, 200001)
    sampled = np.linalg.norm(path_of("quintic").sample(dense).a, axis=1).max()
    # The peak sits between samples 7.5e-6 s apart: |a| there is within 1e-9 of it.
    assert_close(sampled, 10 / math.sqrt(3) * L / T**2, atol=0, rtol=1e-9, msg="quintic peak")


def test_trapezoid_phases_and_one_sided_values(assert_close) -> None:
    path = path_of("trapezoid")
    ta, a = 0.3, path.acceleration
    along = path.sample([ta, ta, T - ta, T - ta, T / 2], side=[-1, 1, -1, 1, 1])
    sdd = along.a @ path.direction
    assert_close(sdd, [a, 0.0, 0.0, -a, 0.0], atol=1e-12, rtol=0, msg="ramp, cruise, ramp")
    cruise = along.v[4] @ path.direction
    assert_close(cruise, L / (T - ta), atol=1e-14, rtol=0, msg="cruise speed L / (T - t_a)")


def test_quintic_has_zero_acceleration_at_both_ends(assert_close) -> None:
    s = path_of("quintic").sample([0.0, T])
    assert_close(s.a, 0.0, atol=1e-15, rtol=0, msg="minimum jerk starts and ends smoothly")


@pytest.mark.parametrize("kind", PROFILES)
def test_time_at_distance_inverts_the_profile(kind, assert_close) -> None:
    path = path_of(kind)
    for s in (0.0, 0.1 * L, 0.5 * L, 0.93 * L, L):
        t = path.time_at_distance(s)
        reached = (path.sample([t]).p[0] - A) @ path.direction
        assert_close(reached, s, atol=1e-12, rtol=0, msg=f"{kind}: s(t(s)) = s")


@settings(max_examples=200, deadline=None)
@given(
    kind=st.sampled_from(list(PROFILES)),
    length=st.floats(1e-3, 10.0),
    duration=st.floats(1e-2, 100.0),
    ramp=st.floats(0.01, 0.49),
)
def test_every_profile_is_monotone_and_bounded(kind, length, duration, ramp, assert_close) -> None:
    profile = Profile(kind, accel_time=ramp * duration if kind == "trapezoid" else None)
    t = np.linspace(0.0, duration, 401)
    side = np.ones_like(t)
    s, sd, sdd = profile.evaluate(t, side, length=length, duration=duration)
    assert np.all(np.diff(s) >= -1e-12 * length) and np.all(sd >= -1e-12 * length / duration)
    assert_close([s[0], s[-1]], [0.0, length], atol=1e-12 * length, rtol=0, msg="0 to L")
    peak = profile.peak_acceleration(length, duration)
    assert np.all(np.abs(sdd) <= peak * (1 + 1e-12))
