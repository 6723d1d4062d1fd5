"""The convergence study's step sets: enough points for every fit, or refused before it runs.

The fourth-order fits need MIN_FIT_POINTS = 4 errors above the round-off floor, which on
Example 3A takes the coarse steps 25 and 20 ms; the lower orders are not fitted there. A
task whose switch times allow too few steps is bad input (exit 2, one line, nothing
written), not a study that runs and fails its orders as NaN.
"""

from __future__ import annotations

import pytest

from validate import pipeline
from validate.__main__ import main
from validate.checks import convergence
from validate.checks.check import convergence_order_id, find
from validate.errors import ValidateError
from validate.task import plan
from validate.task.scenario import load_named

TRAPEZOID_333 = """
name = "trapezoid-333"
title = "Example 3A's line, trapezoid with 0.333 s ramps"
[arm]
l1 = 1.0
l2 = 1.0
m1 = 2.268
m2 = 4.535
g = 9.8
[path]
start = [1.5, 0.0]
end = [1.5, 1.0]
duration = 1.0
[profile]
kind = "trapezoid"
accel_time = 0.333
[simulation]
dt = 0.001
integrator = "rk4"
elbow = "pos"
"""


@pytest.fixture
def trapezoid_333(example3a):
    """Switches at 0.333 and 0.667 s: at dt = 1 ms the only common step is 1 ms."""
    return example3a.with_options(profile="trapezoid", accel_time=0.333)


def test_min_fit_points_is_four_and_exactly_four_fit(example3a, assert_close) -> None:
    assert convergence.MIN_FIT_POINTS == 4
    dts = (0.02, 0.01, 0.005, 0.0025, 0.001)
    exact = tuple(1.0 * h**4 for h in dts)  # 1.6e-7 ... 1e-12 m: the last below the floor
    # Example 3A's quick-study floor: 10 N eps X for N = 1000 steps on X = 1.5 m, 3.3e-12 m.
    floor = convergence.study_floor(example3a.path, convergence.QUICK_FRACTIONS)
    order, fitted, _ = convergence.observed_order(dts, exact, floor=floor)
    assert fitted == (True, True, True, True, False)
    assert_close(order, 4.0, atol=1e-9, rtol=0, msg="slope of an exact quartic")
    three, _, _ = convergence.observed_order(dts[1:], exact[1:], floor=floor)
    assert three != three, "three points above the floor must not make a fit"


def test_lower_orders_are_not_fitted_on_the_coarse_steps(example3a_results) -> None:
    study = example3a_results.convergence
    assert study.dts == convergence.QUICK_FRACTIONS == (0.025, 0.02, 0.01, 0.005, 0.0025, 0.001)
    for r in study.results:
        if r.variant.expected_order == 4:
            assert r.fitted == (True,) * 5 + (False,), r.variant.key
        else:
            assert r.fitted == (False, False) + (True,) * 4, r.variant.key


def test_fourth_order_fits_use_five_points_and_stay_fourth_order(example3a_results) -> None:
    """Measured: 3.970 over 25 to 2.5 ms (3.985 over the three points 10 to 2.5 ms)."""
    for key in convergence.CONTINUOUS_TIME:
        r = example3a_results.convergence.result(key)
        assert sum(r.fitted) >= convergence.MIN_FIT_POINTS
        assert abs(r.observed_order - 4) <= 0.15, r.observed_order
    label = next(v.label for v in convergence.VARIANTS if v.key == "reference_rk4")
    c = find(example3a_results.checks, convergence_order_id(label))
    assert "fit over 5 of 6 timesteps (25 to 2.5 ms" in c.detail, c.detail


def test_the_study_dts_are_distinct_where_targets_round_alike(example3a) -> None:
    """Ramps of 0.33 s at dt = 10 ms leave a 10 ms common step: the targets 25 and 20 ms
    both round to it."""
    sc = example3a.with_options(profile="trapezoid", accel_time=0.33, dt=0.01)
    dts = convergence.study_dts(sc.path, sc.dt, 1.0)
    assert [round(h * 1e3, 4) for h in dts] == [10.0, 5.0, 3.3333, 2.5, 2.0, 1.0]
    assert plan.dividing(sc.path, dts) == dts
    usable, coarse = convergence.require_fit(sc.path, dts, unit=1.0)
    assert usable == dts and coarse == (True, True, False, False, False, False)


def test_a_step_set_just_big_enough_is_accepted_and_one_less_refused(example3a) -> None:
    """Four steps of at least 2.5 ms (25, 20, 10, 5 -> 10, 5, 3.33, 2.5 ms) pass; with
    the common step 5 ms (5, 2.5, 1.67, 1.25 ms) only two are that coarse."""
    ten = example3a.with_options(profile="trapezoid", accel_time=0.33, dt=0.01)
    convergence.require_quick_study(ten.path, ten.arm, ten.dt)
    five = example3a.with_options(profile="trapezoid", accel_time=0.335, dt=0.005)
    assert [round(h * 1e3, 4) for h in convergence.study_dts(five.path, five.dt, 1.0)][:4] == [
        5.0, 2.5, 1.6667, 1.25]  # fmt: skip
    with pytest.raises(ValidateError, match=r"needs 4 timesteps of at least 2\.5 ms"):
        convergence.require_quick_study(five.path, five.arm, five.dt)


def test_pipeline_refuses_before_anything_runs(trapezoid_333, tmp_path) -> None:
    """A model path that does not exist: the refusal names the steps, not the model."""
    absent = tmp_path / "absent.xml"
    for call in (pipeline.run, pipeline.convergence_study):
        with pytest.raises(ValidateError, match="convergence study needs 4") as info:
            call(trapezoid_333, model_path=absent)
        assert "absent.xml" not in str(info.value)
        assert "can take are 1, 0.5" in str(info.value) and "such as 0.1 s" in str(info.value)


def test_cli_refuses_switch_times_that_admit_one_step(tmp_path, capsys) -> None:
    scenario = tmp_path / "trapezoid-333.toml"
    scenario.write_text(TRAPEZOID_333, "utf-8")
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "switch times 0.333 s, 0.667 s" in err and "convergence study" in err
    assert not out.exists(), "a refused run writes nothing (nor the model it generates)"


# The quick study's steps [ms] of each shipped scenario. Example 3A's unit is its 1 s; the
# 1.6 s and 2 s moves of the 1 m arms are slower under gravity than the book's
# (sqrt(g / (l1 + l2)) T = 3.5 and 4.4 against 2.21), so their unit is the book-like 1 s
# of their arm and they keep Example 3A's steps; quintic-light's 1.4 m reach in 1.2 s
# (3.2) gets 2.21 sqrt(1.4 / 9.8) = 0.837 s, whose shares T_c / k of its 1.2 s follow.
# horizontal's 0.4 s ramps cap its steps at 1/20 of them (STEPS_PER_PIECE): 20 ms, then
# the next share of its T_c = 0.4 s, 0.4 s / 21.
SHIPPED_STEPS_MS = {
    "example3a": (25.0, 20.0, 10.0, 5.0, 2.5, 1.0),
    "horizontal": (20.0, 400 / 21, 10.0, 5.0, 2.5, 1.0),
    "long-diagonal": (25.0, 20.0, 10.0, 5.0, 2.5, 1.0),
    "quintic-light": (1200 / 57, 1200 / 72, 1200 / 143, 1200 / 287, 1200 / 574, 1200 / 1434),
}


@pytest.mark.parametrize("name", list(SHIPPED_STEPS_MS))
def test_shipped_scenarios_are_accepted(name) -> None:
    sc = load_named(name)
    convergence.require_quick_study(sc.path, sc.arm, sc.dt)
    dts = convergence.study_dts(sc.path, sc.dt, convergence.time_unit(sc.path, sc.arm))
    assert tuple(h * 1e3 for h in dts) == pytest.approx(SHIPPED_STEPS_MS[name], rel=1e-12)


def test_no_step_is_coarser_than_a_twentieth_of_the_shortest_piece(example3a) -> None:
    """0.25 s ramps: 25 and 20 ms would be 10 and 12.5 steps a ramp; the cap takes 1/20 of
    the ramp, 12.5 ms, then the next share of T_c = 0.25 s, 0.25 / 21; the rest is as for
    Example 3A, whose 0.5 s halves leave its 25 ms uncapped."""
    assert convergence.STEPS_PER_PIECE == 20 and convergence.FOURTH_ORDER_SPAN == 4
    ramp = example3a.with_options(profile="trapezoid", accel_time=0.25)
    assert plan.shortest_piece(ramp.path) == 0.25 and plan.shortest_piece(example3a.path) == 0.5
    dts = convergence.study_dts(ramp.path, ramp.dt, 1.0)
    assert dts == pytest.approx((0.0125, 0.25 / 21, 0.01, 0.005, 0.0025, 0.001), rel=1e-12)
    assert convergence.study_dts(example3a.path, example3a.dt, 1.0) == convergence.QUICK_FRACTIONS
    # 0.35 s ramps leave a 0.3 s cruise: at most 15 ms, and T_c = 0.05 s over 3.33 must
    # round up, to 0.05 / 4 = 12.5 ms (0.05 / 3 = 16.7 ms would be 18 steps a cruise).
    cruise = example3a.with_options(profile="trapezoid", accel_time=0.35)
    assert convergence.study_dts(cruise.path, cruise.dt, 1.0)[:2] == pytest.approx(
        (0.0125, 0.05 / 5), rel=1e-12
    )


def test_a_piece_just_long_enough_is_accepted_and_a_shorter_one_refused(example3a) -> None:
    """The window from 1/20 of the shortest piece down to 2.5 ms must span 4x: a 0.2 s ramp
    (10 ms down to 2.5 ms) is accepted, 0.195 s ramps (9.75 ms) are refused, whatever dt."""
    edge = example3a.with_options(profile="trapezoid", accel_time=0.2)
    convergence.require_quick_study(edge.path, edge.arm, edge.dt)
    for dt in (0.001, 0.0005):
        short = example3a.with_options(profile="trapezoid", accel_time=0.195, dt=dt)
        with pytest.raises(ValidateError, match=r"piece of the motion \(0\.195 s.*at least 0\.2 s"):
            convergence.require_quick_study(short.path, short.arm, short.dt)
    cruise = example3a.with_options(profile="trapezoid", accel_time=0.45)  # cruise 0.1 s
    with pytest.raises(ValidateError, match=r"\(0\.1 s, between the start, switch times"):
        convergence.require_full_study(cruise.path, cruise.arm, cruise.dt)


def test_cli_refuses_a_ramp_too_short_for_an_asymptotic_study(tmp_path, capsys) -> None:
    scenario = tmp_path / "short-ramp.toml"
    scenario.write_text(TRAPEZOID_333.replace("accel_time = 0.333", "accel_time = 0.1"), "utf-8")
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "shortest smooth piece of the motion (0.1 s" in err and "at least 0.2 s" in err
    assert not out.exists()
