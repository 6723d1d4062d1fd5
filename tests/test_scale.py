"""The same verdicts at every mass, length and time scale.

The bounds between computations are atol + round-off of the problem's own scale
(:mod:`validate.checks.tolerances`): 1e6 kg masses or 100 m links pass as the book's arm
does, and a 1e-6 relative change of a mass fails the torque and term checks at each of
those scales. The convergence study takes its steps as shares of the move's duration and
its round-off floor from the path's coordinates, so the book's move at 10 times the
duration and 100 times the lengths (the same accelerations) gets the same verdicts.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
from pathlib import Path

import numpy as np
import pytest

from validate.__main__ import main
from validate.arm import closed_form
from validate.arm.params import Arm
from validate.checks import convergence, terms, tolerances, torques
from validate.checks.check import CheckId
from validate.engines.mujoco_model import RoundTrip
from validate.task import plan, scenario

# The book's Example 3A with [arm], [path] and [profile] to fill in.
TEMPLATE = """name = "{name}"
title = "{name}: Example 3A at another scale"
[arm]
l1 = {l}
l2 = {l}
m1 = {m1}
m2 = {m2}
g = 9.8
[path]
start = [{x}, 0.0]
end = [{x}, {length}]
duration = {duration}
[profile]
kind = "bang-bang"
acceleration = {a}
[simulation]
dt = {dt}
integrator = "rk4"
elbow = "pos"
"""
# name -> (l [m], m1 [kg], m2 [kg], path scale [m], duration [s], dt [s]). The path is
# the book's scaled: x = 1.5 L, y from 0 to L, bang-bang with a = 4 L / T^2.
SCALES = {
    "book": (1.0, 2.268, 4.535, 1.0, 1.0, 0.001),
    "heavy": (1.0, 1e6, 2e6, 1.0, 1.0, 0.001),
    # Lengths and path x100 in the same 1 s: the same angles, 400 m/s^2 along the path.
    "long": (100.0, 2.268, 4.535, 100.0, 1.0, 0.001),
    # Lengths x100 in 10 s (Froude similarity, T ~ sqrt(l / g): the book's 4 m/s^2 and the
    # same ratio of inertial to gravity torques), dt x10 so dt / T is the book's.
    "long-slow": (100.0, 2.268, 4.535, 100.0, 10.0, 0.01),
}
# The checks whose bounds this file is about.
SCALED = {
    CheckId.TORQUE_RNEA,
    CheckId.TORQUE_MJ_INVERSE,
    CheckId.TERM_MASS,
    CheckId.TERM_VELOCITY,
    CheckId.TERM_GRAVITY,
    CheckId.TERM_PASSIVE,
    CheckId.ROUND_TRIP,
    CheckId.BOOK_EQUATIONS,
    CheckId.CONTINUOUS_TIME,
}


def _toml(name: str) -> str:
    l, m1, m2, length, duration, dt = SCALES[name]
    a = 4.0 * length / duration**2
    return TEMPLATE.format(name=name, l=l, m1=m1, m2=m2, x=1.5 * length, length=length,
                           duration=duration, a=a, dt=dt)  # fmt: skip


def _run(folder: Path, name: str) -> tuple[int, dict]:
    """`python -m validate run NAME.toml --out FOLDER --no-report` on a generated model."""
    toml = folder / f"{name}.toml"
    toml.write_text(_toml(name), "utf-8")
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        code = main(["run", str(toml), "--out", str(folder / "out"), "--no-report"])
    return code, json.loads((folder / "out" / f"{name}.json").read_text("utf-8"))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each scale through the CLI once."""
    done: dict[str, tuple[int, dict]] = {}

    def get(name: str) -> tuple[int, dict]:
        if name not in done:
            done[name] = _run(tmp_path_factory.mktemp(name), name)
        return done[name]

    return get


def _failed(doc: dict) -> set[str]:
    return {c["name"] for c in doc["checks"] if not c["passed"]}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["heavy", "long"])
def test_the_book_at_another_scale_passes(runs, name) -> None:
    """1e6 and 2e6 kg on the book's path; 100 m links on the path scaled by 100."""
    code, doc = runs(name)
    assert code == 0, f"{name}: failed {_failed(doc)}"
    assert doc["passed"] is True


@pytest.mark.slow
def test_heavy_arm_was_failing_on_absolute_bounds(runs) -> None:
    """The round-off of torques of 5.5e7 N*m stands far above 1e-9 N*m, and far below the
    bound at that scale: the bound, not the computation, was what did not scale."""
    _, doc = runs("heavy")
    torque = next(c for c in doc["checks"] if c["name"] == CheckId.TORQUE_MJ_INVERSE)
    # The generated pseudo-inertias are 1e-12 m l^2 (1e-6 kg*m^2 here): their I alpha, not
    # round-off, is the gap now, about 1e-13 of the torques and a twentieth of the bound.
    assert 1e-9 < torque["value"] < 0.1 * torque["tolerance"]
    assert "5.5" in torque["reason"] and "e+07 N*m" in torque["reason"], torque["reason"]


@pytest.mark.slow
def test_long_slow_arm_passes(runs) -> None:
    """100 m links in 10 s: the study's steps were fixed at 10 to 1 ms, where a 10 s move of
    100 m leaves L (dt/T)^4 = 1e-10 m at 10 ms and 6e-12 m at 5 ms, one fourth-order point
    above a fixed 1e-11 m floor; at 250 to 10 ms (shares of its 10 s) above the floor
    10 N eps X of its 150 m coordinates it fits five, as the book does."""
    code, doc = runs("long-slow")
    assert code == 0, _failed(doc)
    assert doc["convergence"]["dts"] == pytest.approx([0.25, 0.2, 0.1, 0.05, 0.025, 0.01])


def _verdicts(doc: dict) -> dict[str, bool]:
    return {c["name"]: c["passed"] for c in doc["checks"]}


@pytest.mark.slow
def test_ten_times_the_duration_gives_the_same_verdicts(runs) -> None:
    """The book's move and the same move in 10 T with lengths x100 (a = 4 L / T^2, the same
    accelerations, the same ratio of inertial to gravity torques, so the same angles at the
    same t/T): every check has the same verdict, the study's steps are 10 times the book's,
    its floor 100 times (coordinates x100, the same steps per run), and each variant fits
    the same points to the same order."""
    _, book = runs("book")
    _, slow = runs("long-slow")
    assert _verdicts(slow) == _verdicts(book)
    b, s = book["convergence"], slow["convergence"]
    assert s["dts"] == pytest.approx([10 * h for h in b["dts"]], rel=1e-12)
    assert (b["unit_s"], s["unit_s"]) == (1.0, pytest.approx(10.0, rel=1e-12))
    assert s["roundoff_floor_m"] == pytest.approx(100 * b["roundoff_floor_m"], rel=1e-12)
    for rb, rs in zip(b["runs"], s["runs"], strict=True):
        assert rs["fitted"] == rb["fitted"], rb["key"]
        # The errors are the book's x100 but for round-off, which the fits leave out.
        assert abs(rs["observed_order"] - rb["observed_order"]) < 1e-3, rb["key"]


@pytest.mark.parametrize("factor", [0.1, 10.0, 1e3])
def test_the_study_unit_and_steps_scale_with_the_move(example3a, factor) -> None:
    """Duration x f, lengths and path x f^2 (the book's accelerations): the unit and every
    step of the quick and full studies scale by f, the floor by f^2; a faster or slower
    move of the same arm would not (its unit is its own duration only up to the book's
    sqrt(g / (l1 + l2)) T)."""
    sc = scenario.parse(
        TEMPLATE.format(name="scaled", l=factor**2, m1=2.268, m2=4.535, x=1.5 * factor**2,
                        length=factor**2, duration=factor, a=4.0, dt=0.001 * factor),
        source="scaled.toml",
    )  # fmt: skip
    unit = convergence.time_unit(sc.path, sc.arm)
    assert unit == pytest.approx(factor * convergence.time_unit(example3a.path, example3a.arm))
    for fractions in (convergence.QUICK_FRACTIONS, convergence.STEP_FRACTIONS):
        dts = convergence.study_dts(sc.path, sc.dt, unit, fractions)
        assert dts == pytest.approx([factor * f for f in fractions], rel=1e-12)
        floor = convergence.study_floor(sc.path, dts)
        assert floor == pytest.approx(
            factor**2 * convergence.study_floor(example3a.path, fractions)
        )
    convergence.require_quick_study(sc.path, sc.arm, sc.dt)


def _states(arm: Arm, name: str):
    """The plan's states (every step time, both sides of the switch) of the scaled path."""
    sc = scenario.parse(_toml(name), source=f"{name}.toml")
    return plan.build(sc.path, arm, elbow="pos", dt=sc.dt).states


def _arm(name: str) -> Arm:
    l, m1, m2, *_ = SCALES[name]
    return Arm(l1=l, l2=l, m1=m1, m2=m2, g=9.8)


@pytest.mark.parametrize("name", list(SCALES))
@pytest.mark.parametrize("mass", ["m1", "m2"])
def test_a_millionth_of_a_mass_fails_the_torques_and_terms(name, mass) -> None:
    """A 1e-6 relative change of m1 or m2 between two computations fails the torque check
    and every term the mass enters, at every scale."""
    arm = _arm(name)
    changed = dataclasses.replace(arm, **{mass: getattr(arm, mass) * (1 + 1e-6)})
    s = _states(arm, name)
    parts = closed_form.torques(s.theta, s.omega, s.alpha, arm)
    other = closed_form.torques(s.theta, s.omega, s.alpha, changed).total
    tol = tolerances.torque_tolerance(torques.parts_scale(parts))
    check = torques.torque_agreement("RNEA", parts.total, other, s.t, tol=tol)
    assert not check.passed, f"{name}, {mass}: {check.value} <= {check.tolerance}"

    tau = parts.total
    comparison = terms.compare(
        s.t,
        closed_form.terms(s.theta, s.omega, arm),
        {"changed": closed_form.terms(s.theta, s.omega, changed)},
        passive=np.zeros_like(tau),
        tau=tau,
        alpha=s.alpha,
        trip=RoundTrip(qacc=s.alpha, qfrc_actuator=tau, qfrc_inverse=tau),
    )
    bounds = terms.term_tolerances(comparison)
    # c = m2 l1 l2 sin(theta2) (...) has no m1 in it.
    spoiled = ("mass", "gravity") if mass == "m1" else ("mass", "velocity", "gravity")
    for term in ("mass", "velocity", "gravity"):
        gap = max(g.max_abs for g in comparison.for_term(term))
        check = terms.term_agreement(term, gap, bounds[term], detail="")
        assert check.passed is (term not in spoiled), f"{name}, {mass}, {term}: {gap}"
