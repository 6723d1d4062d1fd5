"""A dt must divide the duration and every switch time to 1e-12 relative (plan.GRID_RTOL).

Decimal dts that divide decimal times exactly are accepted whatever float64 makes of
them; a dt a hair off a divisor (0.001000000001) is refused with exit 2, naming one that
does divide.
"""

from __future__ import annotations

import itertools
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from validate.__main__ import main
from validate.errors import ValidateError
from validate.task import plan
from validate.task.path import Profile, StraightLinePath

DTS = ("0.01", "0.005", "0.0025", "0.002", "0.001", "0.0005", "0.0004", "0.00025", "0.0002",
       "0.000125", "0.0001", "0.00005", "0.003", "0.0003", "0.00015")  # fmt: skip
TIMES = ("0.5", "1", "1.6", "0.4", "1.2", "2", "0.125", "0.0625", "0.333", "0.6", "0.7",
         "0.9", "1.1", "0.35")  # fmt: skip


@pytest.mark.parametrize(("dt", "when"), list(itertools.product(DTS, TIMES)))
def test_decimal_dts_divide_exactly_when_the_decimals_do(dt: str, when: str) -> None:
    """The verdict on float64 inputs is the exact verdict on the decimals the user typed."""
    exact = (Fraction(when) / Fraction(dt)).denominator == 1
    assert plan._divides(float(dt), float(when)) == exact, (dt, when, float(when) / float(dt))


def test_switch_times_computed_by_subtraction_are_still_divided() -> None:
    """A trapezoid's second switch is T - t_a: 1.6 - 0.4 = 1.2000000000000002."""
    assert 1.6 - 0.4 != 1.2
    assert plan._divides(0.00025, 1.6 - 0.4) and plan._divides(0.001, 1.6 - 0.4)


def test_just_inside_passes_and_just_outside_fails() -> None:
    """500 steps of 0.5 s / 500, with dt scaled by (1 + r): accepted at r = 0.5e-12,
    refused at r = 2e-12 (GRID_RTOL = 1e-12 relative)."""
    assert plan.GRID_RTOL == 1e-12
    dt = 0.5 / 500
    assert plan._divides(dt * (1 + 0.5e-12), 0.5)
    assert not plan._divides(dt * (1 + 2e-12), 0.5)
    assert not plan._divides(dt * (1 - 2e-12), 0.5)


def test_a_dt_a_hair_off_is_refused_naming_one_that_divides(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["example3a", "--dt", "0.001000000001", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "dt = 0.001000000001 s does not divide" in err
    assert "such as 0.001 s" in err
    assert not out.exists(), "a refused run writes nothing"


@pytest.mark.parametrize("dt", [0.001, 0.0005, 0.00025, 0.002, 0.0025, 0.005, 0.01])
def test_typed_dts_divide_a_half_second_move(example3a, dt: float) -> None:
    short = example3a.with_options(end=(1.5, 0.25), duration=0.5, dt=dt)
    plan.check_timestep(short.path, dt)
    assert len(plan.step_grid(short.path, dt)) == round(0.5 / dt) + 1


def test_a_dt_that_does_not_divide_the_switch_time_is_refused(example3a) -> None:
    with pytest.raises(ValidateError, match=r"does not divide the switch time 0\.5 s"):
        plan.check_timestep(example3a.path, 0.2)


# A grid point is i (T / n), within an ulp of T of i dt; a switch time typed as a decimal is
# within half an ulp of its value: two of them differ from a whole number of dts by at
# most a few eps T.
GRID_ROUNDOFF = 4 * np.finfo(float).eps


@settings(max_examples=300, deadline=None)
@given(
    mantissa=st.sampled_from((1, 2, 25, 3, 4, 5, 125, 7)),
    exponent=st.integers(2, 5),
    steps=st.integers(2, 20_000),
    ramp=st.floats(0.0, 1.0),
    kind=st.sampled_from(("bang-bang", "trapezoid")),
)
@example(mantissa=1, exponent=3, steps=700, ramp=0.0, kind="bang-bang")  # 0.7 s at 1 ms
@example(mantissa=1, exponent=3, steps=1200, ramp=0.3, kind="trapezoid")
def test_the_step_grid_holds_every_switch_time_where_it_is(
    mantissa: int, exponent: int, steps: int, ramp: float, kind: str
) -> None:
    """For a dt and times typed as decimals (T = n dt, a trapezoid's ramp t_a = k dt): the
    grid has n + 1 points, one dt apart to round-off, and a switch time at step k is grid
    point k exactly (the plan's states at a switch are its grid point's); a switch off
    the grid (an odd n for bang-bang's T/2) is refused."""
    dt_typed = Decimal(mantissa).scaleb(-exponent)
    dt, T = float(dt_typed), float(steps * dt_typed)
    if kind == "bang-bang":
        profile, on_grid = Profile("bang-bang"), {steps // 2: 0.5 * T}
    else:
        k = 1 + int(ramp * (steps - 3) / 2)  # 1 <= k < n / 2
        if 2 * k >= steps:
            return
        ta = float(k * dt_typed)
        profile, on_grid = Profile("trapezoid", accel_time=ta), {k: ta, steps - k: T - ta}
    path = StraightLinePath(np.array([1.5, 0.0]), np.array([1.5, 1.0]), T, profile)
    if kind == "bang-bang" and steps % 2:
        with pytest.raises(ValidateError, match="does not divide the switch time"):
            plan.step_grid(path, dt)
        return
    t = plan.step_grid(path, dt)
    assert len(t) == steps + 1 and t[0] == 0.0
    assert abs(t[-1] - T) <= GRID_ROUNDOFF * T, (t[-1], T)
    assert np.all(np.abs(np.diff(t) - dt) <= GRID_ROUNDOFF * T), "one dt between grid points"
    for index, ts in on_grid.items():
        assert ts in path.switch_times
        assert t[index] == ts, f"switch {ts!r} s is step {index}, the grid has {t[index]!r}"


def test_suggest_dt_takes_the_largest_of_1_2_5_below_dt(example3a) -> None:
    assert plan.suggest_dt(0.003, [1.0, 0.5]) == 0.002  # not 0.001: largest first
    assert plan.suggest_dt(0.007, [1.0]) == 0.005


def test_a_dt_of_more_than_max_steps_is_refused_by_the_grid(example3a) -> None:
    dt = example3a.path.duration / (plan.MAX_STEPS + 1)
    with pytest.raises(ValidateError, match="more than the 4e\\+06 the harness runs"):
        plan.check_timestep(example3a.path, dt)
