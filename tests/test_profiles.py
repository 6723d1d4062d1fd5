"""Motion profiles (bang-bang, trapezoid, quintic), their scenario parameters, and the
feasibility judgement made before anything runs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import assert_close
from hypothesis import given, settings
from hypothesis import strategies as st

from validate.errors import ValidateError
from validate.task import feasibility, scenario
from validate.task.path import Profile, StraightLinePath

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
def test_rest_to_rest_from_start_to_end(kind) -> None:
    s = path_of(kind).sample([0.0, T], side=[1, -1])
    assert_close(s.p, [A, B], atol=1e-15, rtol=0, msg=f"{kind}: end points")
    assert_close(s.v, 0.0, atol=1e-15, rtol=0, msg=f"{kind}: at rest at both ends")


@pytest.mark.parametrize("kind", PROFILES)
def test_velocity_and_acceleration_are_derivatives(kind) -> None:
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


def test_switch_times_and_peak_accelerations() -> None:
    assert path_of("bang-bang").switch_times == (T / 2,)
    assert path_of("trapezoid").switch_times == (0.3, T - 0.3)
    assert path_of("quintic").switch_times == ()  # smooth: nothing for the grid to hit
    assert path_of("bang-bang").acceleration == 4 * L / T**2
    assert path_of("trapezoid").acceleration == L / (0.3 * (T - 0.3))
    dense = np.linspace(0, T, 200001)
    sampled = np.linalg.norm(path_of("quintic").sample(dense).a, axis=1).max()
    # The peak sits between samples 7.5e-6 s apart: |a| there is within 1e-9 of it.
    assert_close(sampled, 10 / math.sqrt(3) * L / T**2, atol=0, rtol=1e-9, msg="quintic peak")


def test_trapezoid_phases_and_one_sided_values() -> None:
    path = path_of("trapezoid")
    ta, a = 0.3, path.acceleration
    along = path.sample([ta, ta, T - ta, T - ta, T / 2], side=[-1, 1, -1, 1, 1])
    sdd = along.a @ path.direction
    assert_close(sdd, [a, 0.0, 0.0, -a, 0.0], atol=1e-12, rtol=0, msg="ramp, cruise, ramp")
    cruise = along.v[4] @ path.direction
    assert_close(cruise, L / (T - ta), atol=1e-14, rtol=0, msg="cruise speed L / (T - t_a)")


def test_quintic_has_zero_acceleration_at_both_ends() -> None:
    s = path_of("quintic").sample([0.0, T])
    assert_close(s.a, 0.0, atol=1e-15, rtol=0, msg="minimum jerk starts and ends smoothly")


@pytest.mark.parametrize("kind", PROFILES)
def test_time_at_distance_inverts_the_profile(kind) -> None:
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
def test_every_profile_is_monotone_and_bounded(kind, length, duration, ramp) -> None:
    profile = Profile(kind, accel_time=ramp * duration if kind == "trapezoid" else None)
    t = np.linspace(0.0, duration, 401)
    side = np.ones_like(t)
    s, sd, sdd = profile.evaluate(t, side, length=length, duration=duration)
    assert np.all(np.diff(s) >= -1e-12 * length) and np.all(sd >= -1e-12 * length / duration)
    assert_close([s[0], s[-1]], [0.0, length], atol=1e-12 * length, rtol=0, msg="0 to L")
    peak = profile.peak_acceleration(length, duration)
    assert np.all(np.abs(sdd) <= peak * (1 + 1e-12))


GOOD = (scenario.resources.files("validate.task") / "scenarios" / "example3a.toml").read_text()


def variant(profile: str, **replace: str) -> str:
    text = GOOD.replace('kind = "bang-bang"', f'kind = "{profile}"', 1)
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new, 1)
    return text


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (variant("trapezoid", **{"acceleration = 4.0": ""}), "missing key profile.accel_time"),
        (variant("trapezoid", **{"acceleration = 4.0": "accel_time = 0.5"}), "shorter than half"),
        (variant("trapezoid", **{"acceleration = 4.0": "accel_time = -0.1"}), "must be a positive"),
        (
            variant("trapezoid", **{"acceleration = 4.0": "accel_time = 0.25\nacceleration = 4"}),
            "set profile.acceleration = 5.33333",
        ),
        (variant("quintic"), "profile.acceleration is not a parameter of a quintic profile"),
        (variant("bang-bang", **{"acceleration = 4.0": "accel_time = 0.2"}), "not a parameter"),
        (variant("s-curve"), "is not one of bang-bang, trapezoid, quintic"),
    ],
    ids=["no-ramp", "ramp-too-long", "negative-ramp", "wrong-accel", "quintic-accel",
         "bang-bang-ramp", "unknown"],
)  # fmt: skip
def test_bad_profile_parameters_are_refused(text, message) -> None:
    with pytest.raises(ValidateError, match=message):
        scenario.parse(text, source="test")


def test_profile_parameters_are_parsed() -> None:
    trapezoid = scenario.parse(
        variant("trapezoid", **{"acceleration = 4.0": "accel_time = 0.25"}), source="t"
    )
    assert (trapezoid.accel_time, trapezoid.switch_times) == (0.25, (0.25, 0.75))
    assert trapezoid.acceleration == 1.0 / (0.25 * 0.75)
    quintic = scenario.parse(variant("quintic", **{"acceleration = 4.0": ""}), source="t")
    assert (quintic.switch_times, quintic.switch_time) == ((), None)
    bang = scenario.parse(GOOD.replace("acceleration = 4.0", ""), source="t")
    assert bang.acceleration == 4.0  # derived from L and T when not declared


def task(start, end, *, l1=1.0, l2=1.0, elbow="pos", kind="bang-bang") -> scenario.Scenario:
    text = (
        GOOD.replace("start = [1.5, 0.0]", f"start = {list(start)}")
        .replace("end = [1.5, 1.0]", f"end = {list(end)}")
        .replace("l1 = 1.0", f"l1 = {l1}")
        .replace("l2 = 1.0", f"l2 = {l2}")
        .replace('elbow = "pos"', f'elbow = "{elbow}"')
        .replace("acceleration = 4.0", "accel_time = 0.2" if kind == "trapezoid" else "")
        .replace('kind = "bang-bang"', f'kind = "{kind}"')
    )
    return scenario.parse(text, source="task")


@pytest.mark.parametrize(
    ("start", "end", "lengths", "message"),
    [
        ((1.5, 0.0), (2.1, 0.0), (1.0, 1.0), r"target \(2\.1, 0\) is outside the workspace "
         r"\(reach 2 m\) at t = 1\.00 s"),
        ((0.5, 0.2), (-0.5, 0.2), (1.0, 0.6), r"outside the workspace \(reach 1\.6 m, inner "
         r"radius 0\.4 m\) at t = 0\.50 s"),
        ((1.0, 0.0), (1.9995, 0.0), (1.0, 1.0), r"singularity theta2 = 0 \(arm stretched\) at "
         r"t = 1\.00 s"),
        ((0.3, 0.02), (-0.3, 0.02), (1.0, 1.0), r"singularity theta2 = \+-pi \(arm folded\) at "
         r"t = 0\.50 s"),
    ],
    ids=["reach", "inner-radius", "stretched", "folded"],
)  # fmt: skip
@pytest.mark.parametrize("kind", PROFILES)
def test_infeasible_tasks_are_refused_with_time_and_point(start, end, lengths, message, kind):
    sc = task(start, end, l1=lengths[0], l2=lengths[1], kind=kind)
    with pytest.raises(ValidateError, match=message):
        feasibility.check(sc)


def test_beyond_the_books_90_degrees_is_a_warning_not_a_refusal() -> None:
    near_base = feasibility.check(task((1.7, -0.6), (-0.6, 1.7)))
    assert (
        near_base.warnings and "theta2 reaches 134.23 deg at t = 0.500 s" in near_base.warnings[0]
    )
    assert "book's |theta2| <= 90 deg" in near_base.warnings[0]
    # The segment's point nearest joint 1 is (0.55, 0.55): r^2 = 0.605 m^2, law of cosines.
    assert_close(near_base.max_abs_theta2, math.acos((0.605 - 2) / 2), atol=0, rtol=1e-14,
                 msg="theta2 at the nearest point")  # fmt: skip
    book = feasibility.check(scenario.load_named("example3a"))
    assert book.warnings == ()
    # At t = 0, (1.5, 0) is the line's point nearest joint 1: cos theta2 = (2.25 - 2) / 2.
    assert_close(book.max_abs_theta2, math.acos(0.125), atol=0, rtol=1e-14,
                 msg="Example 3A's largest theta2 (82.82 deg)")  # fmt: skip
