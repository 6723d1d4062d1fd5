"""The bang-bang profile: ends, continuity, and the one-sided values at the switch."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_close

from validate.task.path import StraightLinePath


@pytest.fixture
def path(example3a) -> StraightLinePath:
    return example3a.path


def test_starts_and_ends_at_rest_on_the_points(path) -> None:
    s = path.sample([0.0, 1.0], side=[1, -1])
    assert_close(s.p, [[1.5, 0.0], [1.5, 1.0]], atol=1e-15, rtol=0, msg="end points")
    assert_close(s.v, 0.0, atol=1e-15, rtol=0, msg="at rest at both ends")
    assert_close(s.a, [[0.0, 4.0], [0.0, -4.0]], atol=0, rtol=0, msg="+-4 m/s^2")


def test_one_sided_values_at_the_switch(path) -> None:
    left, right = path.sample([0.5, 0.5], side=[-1, 1]).a[:, 1]
    assert (left, right) == (4.0, -4.0)
    s = path.sample([0.5, 0.5], side=[-1, 1])
    assert_close(s.p[0], s.p[1], atol=0, rtol=0, msg="position continuous at the switch")
    assert_close(s.v[0], [0.0, 2.0], atol=1e-15, rtol=0, msg="peak speed a T / 2 = 2 m/s")


def test_velocity_and_acceleration_are_derivatives_of_position(path) -> None:
    t = np.linspace(0.01, 0.99, 99)
    t = t[np.abs(t - 0.5) > 2e-3]
    h = 1e-5
    s = path.sample(t)
    dp = (path.sample(t + h).p - path.sample(t - h).p) / (2 * h)
    dv = (path.sample(t + h).v - path.sample(t - h).v) / (2 * h)
    assert_close(s.v, dp, atol=1e-9, rtol=0, msg="v = dp/dt")
    assert_close(s.a, dv, atol=1e-8, rtol=0, msg="a = dv/dt")
    assert_close(s.p[:, 0], 1.5, atol=0, rtol=0, msg="the path is the line x = 1.5 m")
