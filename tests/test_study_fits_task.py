"""The convergence study's steps and bounds fit the task (issue 18, item 4).

Every study step divides the duration and every switch time, so each study grid holds the
switch times exactly and no step straddles a jump of the acceleration; the continuous-time
bound takes the task's own fourth-order scale, (l1 + l2) T h^4 max|theta^(5)| / 5!, where
that is above the per-metre share (a path near the base).
"""

from __future__ import annotations

from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from validate.checks import convergence, tolerances
from validate.checks.check import CheckId, find
from validate.engines import mujoco_arm
from validate.task import plan
from validate.task.path import Profile, StraightLinePath
from validate.task.scenario import default_model_path, load_file

BOOK_ARM = """
[arm]
l1 = 1.0
l2 = 1.0
m1 = 2.268
m2 = 4.535
g = 9.8
"""


def _scenario(tmp_path: Path, name: str, start, end, profile: str, dt: float = 0.001):
    text = (
        f'name = "{name}"\ntitle = "{name}"\n{BOOK_ARM}\n[path]\nstart = {list(start)}\n'
        f"end = {list(end)}\nduration = 1.0\n[profile]\n{profile}\n[simulation]\n"
        f'dt = {dt}\nintegrator = "rk4"\nelbow = "pos"\n'
    )
    file = tmp_path / f"{name}.toml"
    file.write_text(text)
    return load_file(file)


def _quick_checks(sc):
    """The checks of the quick study a run's depth stage makes (ConvergenceStage)."""
    model = mujoco_arm.load(default_model_path())
    arm = mujoco_arm.facts(model).arm
    convergence.require_quick_study(sc.path, sc.arm, sc.dt)
    unit = convergence.time_unit(sc.path, sc.arm)
    dts = convergence.study_dts(sc.path, sc.dt, unit)
    study = convergence.run(model, sc.path, arm, elbow=sc.elbow, dts=dts, unit=unit)
    return study, convergence.checks_of(study, sc.path, arm, elbow=sc.elbow)


NEAR_BASE = ((0.3, -1.0), (0.3, 1.0), 'kind = "bang-bang"')  # 2 m, 0.3 m from the base


@pytest.mark.parametrize("dt", [0.001, 0.0005])
def test_a_path_near_the_base_passes_the_continuous_time_check(tmp_path, dt) -> None:
    """Its fourth-order error at 1 ms is 2.1e-9 m, above 1e-9 m per metre of its 2 m; the
    bound from its own joint motion (1.7e-7 m) holds it, every convergence check passes."""
    sc = _scenario(tmp_path, "near-base", *NEAR_BASE, dt=dt)
    _, checks = _quick_checks(sc)
    c = find(checks, CheckId.CONTINUOUS_TIME)
    assert c.value > tolerances.CONTINUOUS_TIME_PER_METRE * sc.path.length, "the per-metre"
    assert c.passed and "fourth-order truncation" in c.reason, (c.value, c.tolerance)
    assert all(check.passed for check in checks), [ch.name for ch in checks if not ch.passed]


def test_the_full_study_of_a_path_near_the_base_passes(tmp_path) -> None:
    from validate import pipeline

    sc = _scenario(tmp_path, "near-base", *NEAR_BASE)
    found = pipeline.convergence_study(sc, model_path=default_model_path())
    assert all(c.passed for c in found.checks), [c.name for c in found.checks if not c.passed]


@pytest.mark.parametrize(
    "profile",
    ['kind = "quintic"', 'kind = "trapezoid"\naccel_time = 0.35'],
    ids=["quintic", "trapezoid-0.35"],
)
def test_every_convergence_check_passes_on_smooth_and_awkward_profiles(tmp_path, profile):
    sc = _scenario(tmp_path, "task", (1.5, 0.0), (1.5, 1.0), profile)
    _, checks = _quick_checks(sc)
    assert all(c.passed for c in checks), [(c.name, c.value) for c in checks if not c.passed]


@pytest.mark.parametrize("ramp", ["0.25", "0.3"])
def test_trapezoids_with_short_ramps_fit_fourth_order(tmp_path, ramp) -> None:
    sc = _scenario(
        tmp_path, "trapezoid", (1.5, 0.0), (1.5, 1.0), f'kind = "trapezoid"\naccel_time = {ramp}'
    )
    study, checks = _quick_checks(sc)
    for step in study.dts:  # the steps do put the switch times on the grid
        assert plan.dividing(sc.path, (step,)) == (step,)
    assert all(c.passed for c in checks), [(c.name, c.value) for c in checks if not c.passed]


def test_the_derived_term_leaves_the_shipped_bounds_as_they_were(example3a) -> None:
    """Example 3A's truncation at 1 ms is 2.8e-11 m, below its 1e-9 m: the bound and its
    reason are the per-metre ones."""
    h = 0.001
    t = convergence.continuous_time_truncation(example3a.path, example3a.arm, elbow="pos", dt=h)
    assert 1e-11 < t < 1e-10
    with_it = tolerances.continuous_time_tolerance(1.0, 1.5, 1000, t)
    assert with_it == tolerances.continuous_time_tolerance(1.0, 1.5, 1000)


# A grid point is i (T / n), within an ulp of T of i dt; see test_timestep_divides.
GRID_ROUNDOFF = 4 * np.finfo(float).eps


@settings(max_examples=120, deadline=None)
@given(
    steps=st.integers(40, 4000),
    mantissa=st.sampled_from((1, 2, 25, 5, 125)),
    exponent=st.integers(3, 4),
    ramp=st.floats(0.0, 1.0),
    kind=st.sampled_from(("bang-bang", "trapezoid", "quintic")),
    full=st.booleans(),
)
@example(steps=1000, mantissa=1, exponent=3, ramp=0.5, kind="trapezoid", full=False)  # 0.25 s
@example(steps=1000, mantissa=1, exponent=3, ramp=0.7, kind="trapezoid", full=True)  # 0.35 s
def test_every_study_step_puts_every_switch_time_on_its_grid(
    steps: int, mantissa: int, exponent: int, ramp: float, kind: str, full: bool
) -> None:
    """For a task typed in decimals with a dt that divides its times, each step the study
    takes (study_dts, quick or full) divides the duration and every switch time, and its
    grid (plan.step_grid) holds each switch time exactly at its step."""
    dt_typed = Decimal(mantissa).scaleb(-exponent)
    dt, T = float(dt_typed), float(steps * dt_typed)
    if kind == "trapezoid":
        k = 1 + int(ramp * (steps - 3) / 2)
        if 2 * k >= steps:
            return
        profile = Profile("trapezoid", accel_time=float(k * dt_typed))
    elif kind == "bang-bang":
        if steps % 2:
            return
        profile = Profile("bang-bang")
    else:
        profile = Profile("quintic")
    path = StraightLinePath(np.array([1.5, 0.0]), np.array([1.5, 1.0]), T, profile)
    fractions = convergence.STEP_FRACTIONS if full else convergence.QUICK_FRACTIONS
    dts = convergence.study_dts(path, dt, T, fractions)
    assert len(set(dts)) == len(dts) and list(dts) == sorted(dts, reverse=True)
    cap = plan.shortest_piece(path) / convergence.STEPS_PER_PIECE  # the asymptotic range
    assert dts[0] <= cap * (1 + plan.GRID_RTOL), (dts[0], cap)
    for h in dts:
        t = plan.step_grid(path, h)  # raises unless h divides every time of the task
        assert abs(t[-1] - T) <= GRID_ROUNDOFF * T
        assert np.all(np.abs(np.diff(t) - h) <= GRID_ROUNDOFF * T)
        for ts in path.switch_times:
            i = round(ts / h)
            assert abs(ts / h - i) <= plan.GRID_RTOL * max(1.0, ts / h)
            assert t[i] == ts
