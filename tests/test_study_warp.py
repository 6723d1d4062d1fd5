"""The convergence study on MuJoCo Warp: the held variants batched over worlds, fitted
above float32's floor; the tracking verification at that floor. (`--engine warp` without
the extra: tests/test_mujoco_warp.py.)

The Warp runs are marked `warp` and short: Example 3A's four coarsest study steps (25 to
5 ms, 200 steps at the finest), not the full study.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from validate.checks import convergence, study_warp, tolerances, tolerances_float32, tracking
from validate.checks.check import CheckId, convergence_order_id, find
from validate.checks.study import VARIANTS, WARP_EXPLANATION
from validate.engines import mujoco_arm
from validate.engines import mujoco_warp as warp_engine
from validate.task import plan

needs_warp = pytest.mark.skipif(
    not warp_engine.available(), reason=f"needs the warp extra: {warp_engine.INSTALL}"
)
# Example 3A's coarsest study steps [s]: the two coarse ones and two of the finer.
DTS = (0.025, 0.02, 0.01, 0.005)
COARSE = (True, True, False, False)
HELD = [v for v in VARIANTS if v.controls != "stages"]


def _study(model, path, arm):  # type: ignore[no-untyped-def]
    return study_warp.run(
        model, path, arm, elbow="pos", dts=DTS, coarse_steps=COARSE,
        scale=path.position_scale, unit=path.duration,
    )  # fmt: skip


@pytest.fixture(scope="module", name="warp_study")
def _warp_study(example3a, model_path):  # type: ignore[no-untyped-def]
    model = mujoco_arm.load(model_path)
    return model, _study(model, example3a.path, mujoco_arm.facts(model).arm)


@pytest.mark.warp
@needs_warp
def test_held_variants_on_warp_have_their_orders(warp_study, example3a) -> None:  # type: ignore[no-untyped-def]
    model, study = warp_study
    assert study.engine == "warp" and [r.variant.key for r in study.results] == [
        v.key for v in HELD
    ]
    assert [k for k, _ in study.not_run] == ["rk4_mjcb_control", "reference_rk4"]
    # Its explanation points at no continuous-time runs: it has none.
    assert study.explanation == WARP_EXPLANATION and "continuous-time" not in study.explanation
    checks = convergence.checks_of(study, example3a.path)
    # One order check per variant run, and no continuous-time check: its runs are not made.
    assert [c.name for c in checks] == [convergence_order_id(v.label) for v in HELD]
    assert all(c.passed for c in checks), [c.detail for c in checks if not c.passed]
    # MuJoCo C at the same steps: Warp's errors are C's within each run's float32 floor.
    c_study = convergence.run(
        model, example3a.path, mujoco_arm.facts(model).arm, elbow="pos", dts=DTS,
        unit=example3a.path.duration, coarse=0,
    )  # fmt: skip
    for r in study.results:
        theirs = np.array(c_study.result(r.variant.key).errors)
        assert (np.abs(np.array(r.errors) - theirs) <= np.array(study.fit_floors_m)).all()


@pytest.mark.warp
@needs_warp
def test_study_worlds_in_another_launch_give_the_same_study(warp_study, example3a) -> None:  # type: ignore[no-untyped-def]
    # As pipeline.gather does: RK4's study worlds after other worlds of the same launch.
    model, study = warp_study
    arm = mujoco_arm.facts(model).arm
    w = study_warp.worlds(model, example3a.path, arm, elbow="pos", dts=DTS)["rk4"]
    other = w.ctrls[-1][:50]
    s = plan.build(example3a.path, arm, elbow="pos", dt=0.005).states
    runs = warp_engine.simulate_refined(
        model, s.theta[0], s.omega[0], [other, *w.ctrls], dts=[0.005, *w.dts], integrator="rk4"
    )
    again = study_warp.run(
        model, example3a.path, arm, elbow="pos", dts=DTS, coarse_steps=COARSE,
        scale=example3a.path.position_scale, unit=example3a.path.duration,
        ran={"rk4": runs[1:]},
    )  # fmt: skip
    assert again.results == study.results
    # The runs handed in are the ones used: the two holdings swapped give another study.
    shuffled = study_warp.run(
        model, example3a.path, arm, elbow="pos", dts=DTS, coarse_steps=COARSE,
        scale=example3a.path.position_scale, unit=example3a.path.duration,
        ran={"rk4": [*runs[1 + len(DTS) :], *runs[1 : 1 + len(DTS)]]},
    )  # fmt: skip
    assert shuffled.result("rk4_midpoint") != study.result("rk4_midpoint")


@pytest.mark.warp
@needs_warp
def test_a_wrong_order_fails_on_warp(warp_study) -> None:  # type: ignore[no-untyped-def]
    _, study = warp_study
    # RK4 with the torque held at step starts is first order: judged at 2, it fails.
    start = study.result("rk4_start")
    check = convergence.convergence_order(start.variant.label, start.observed_order, 2, detail="")
    assert not check.passed and abs(start.observed_order - 1.0) < tolerances.ORDER.value


@pytest.mark.warp
@needs_warp
def test_damping_in_the_model_fails_the_orders_on_warp(example3a, model_path) -> None:  # type: ignore[no-untyped-def]
    model = mujoco_arm.load(model_path)
    arm = mujoco_arm.facts(model).arm
    model.dof_damping[:] = 0.5  # N*m*s/rad: the book's torques then leave an error of physics
    checks = convergence.checks_of(_study(model, example3a.path, arm), example3a.path)
    rk4 = find(checks, convergence_order_id("MuJoCo RK4, held at midpoints"))
    assert not rk4.passed


def test_float32_floor_is_left_out_of_the_fit_and_named() -> None:
    # A second-order error with float32's noise of a few um beneath: Warp at 25 ms to 0.25 ms.
    dts = (0.025, 0.02, 0.01, 0.005, 0.0025, 0.001, 0.0005, 0.00025)
    floors = tuple(tolerances_float32.float32_fit_floor(1.5, round(1.0 / dt)) for dt in dts)
    errors = tuple(0.46 * dt**2 + 3e-6 * (k % 2) for k, dt in enumerate(dts))
    rk4 = next(v for v in VARIANTS if v.key == "rk4_midpoint")
    r = study_warp.fit(rk4, errors, dts, floors, (True, True, *[False] * 6))
    # 2.5 ms and finer are within the floor: only 10 and 5 ms stand above it among the finer
    # steps, too few, so the coarse ones enter; the floor starts at 2.5 ms.
    assert r.fitted == (True, True, True, True, False, False, False, False)
    assert abs(r.observed_order - 2.0) < tolerances.ORDER.value
    assert r.floor_from_dt == 0.0025
    # A first-order variant whose errors stand clear of the floor keeps its fit as in C's.
    euler = next(v for v in VARIANTS if v.key == "euler")
    r = study_warp.fit(
        euler, tuple(1.1 * dt for dt in dts), dts, floors, (True, True, *[False] * 6)
    )
    assert r.fitted == (False, False, *[True] * 6) and r.floor_from_dt is None
    # An error that is flat (physics, not the integrator) fits order 0 and fails.
    flat = study_warp.fit(rk4, (1e-3,) * 8, dts, floors, (True, True, *[False] * 6))
    assert abs(flat.observed_order) < 0.01


def _tracking_at(example3a, errors_m: tuple[float, float, float], *, offset: float = 0.0):  # type: ignore[no-untyped-def]
    """TrackingStage on runs at dt = 4 ms, dt/2, dt/4 whose largest error is `errors_m`
    (across the path, a half sine over the move), plus `offset` (an error that does not
    vanish as dt -> 0), as MuJoCo Warp's float32 runs."""
    dt = 0.004
    run_plan = plan.build(example3a.path, example3a.arm, elbow="pos", dt=dt)
    p = run_plan.states.path.p[: run_plan.n_grid]
    shape = np.sin(np.pi * run_plan.t_grid / example3a.path.duration)

    def rerun(k: int, err: float) -> SimpleNamespace:
        # The stage reads a rerun at dt/k on the run's grid (every k-th row) only.
        site = p + np.outer(err * shape + offset, run_plan.path.normal)
        fine = np.repeat(site, k, axis=0)[: (len(p) - 1) * k + 1]
        ctrl = np.zeros(((len(p) - 1) * k, 2))
        return SimpleNamespace(dt=dt / k, ctrl=ctrl, rollout=SimpleNamespace(site=fine))

    runs = [rerun(k, e) for k, e in zip((1, 2, 4), errors_m, strict=True)]
    evidence = SimpleNamespace(
        plan=run_plan, rollout=runs[0].rollout, reruns=tuple(runs[1:]), float32=True,
        scenario=example3a.with_options(dt=dt),
    )  # fmt: skip
    stage = tracking.TrackingStage()
    result = stage.run(evidence)  # type: ignore[arg-type]
    return result, stage.checks(result, evidence)  # type: ignore[arg-type]


def test_verification_at_the_float32_floor_passes_and_says_so(example3a) -> None:  # type: ignore[no-untyped-def]
    # Warp at dt = 4 ms: above the floor at dt, at it at dt/2 and dt/4.
    result, checks = _tracking_at(example3a, (9.09e-6, 2.87e-6, 2.93e-6))
    r = result.summary.refinement
    assert r.floor == pytest.approx(tolerances_float32.float32_verification_floor(1.5, 1000))
    for name in (CheckId.TRACKING_ORDER, CheckId.TRACKING_VANISHES):
        check = find(checks, name)
        assert check.passed, check.detail
        assert "float32's floor" in check.detail and "physics differs" not in check.detail


def test_verification_at_the_float32_floor_still_fails_an_error_of_physics(example3a) -> None:  # type: ignore[no-untyped-def]
    # The same runs with 1e-4 m that does not shrink with dt (damping, a wrong mass).
    _, checks = _tracking_at(example3a, (9.09e-6, 2.87e-6, 2.93e-6), offset=1e-4)
    vanishes = find(checks, CheckId.TRACKING_VANISHES)
    assert not vanishes.passed and "physics differs" in vanishes.detail
    # An error that grows as dt shrinks, as float32's round-off does (Warp on the long
    # diagonal at dt = 0.25 ms), still fails, but is not called the physics.
    _, checks = _tracking_at(example3a, (6.7e-5, 1.5e-4, 3.0e-4))
    vanishes = find(checks, CheckId.TRACKING_VANISHES)
    assert not vanishes.passed and "physics differs" not in vanishes.detail
    assert "as float32's round-off does over twice the steps" in vanishes.detail


def test_mujoco_c_study_json_has_no_warp_keys(example3a) -> None:  # type: ignore[no-untyped-def]
    from validate.checks.study import ConvergenceStudy
    from validate.results import jsonable

    doc = json.loads(json.dumps(jsonable(ConvergenceStudy((0.01,), (), 1e-11, 1.0))))
    assert set(doc) == {"dts", "unit_s", "roundoff_floor_m", "explanation", "runs"}


def test_a_warp_study_says_what_it_did_not_run_and_where_its_floor_is(model_path) -> None:  # type: ignore[no-untyped-def]
    from validate import provenance
    from validate.checks.study import NOT_RUN_REASON, ConvergenceStudy
    from validate.render import text
    from validate.results import StudyResults

    dts = (0.025, 0.02, 0.01, 0.005, 0.0025, 0.001)
    floors = tuple(tolerances_float32.float32_fit_floor(1.5, round(1.0 / dt)) for dt in dts)
    coarse = (True, True, *[False] * 4)
    rk4 = next(v for v in VARIANTS if v.key == "rk4_midpoint")
    r = study_warp.fit(rk4, tuple(0.46 * dt**2 + 3e-6 for dt in dts), dts, floors, coarse)
    study = ConvergenceStudy(
        dts, (r,), max(floors), 1.0, engine="warp", fit_floors_m=floors,
        not_run=(("reference_rk4", "harness RK4"),), not_run_reason=NOT_RUN_REASON,
    )  # fmt: skip
    engine = {"engine": "warp", "engine_version": "v", "precision": "float32", "device": "cpu"}
    checks = (convergence.convergence_order(rk4.label, r.observed_order, 2, detail=""),)
    env = provenance.environment(model_path)
    results = StudyResults("example3a", "Example 3A", "pos", study, checks, env, engine)
    shown = text.study(results)
    assert "at float32's floor from dt = 2.5 ms" in shown and "harness RK4: not run" in shown
    doc = json.loads(results.to_json())
    assert doc["settings"]["engine"] == "warp" and doc["settings"]["precision"] == "float32"
    assert doc["convergence"]["not_run"] == [{"key": "reference_rk4", "label": "harness RK4"}]
    assert doc["convergence"]["runs"][0]["floor_from_dt_s"] == 0.0025


def test_a_diverged_run_is_not_at_float32s_floor(model_path) -> None:  # type: ignore[no-untyped-def]
    """A non-finite error (a diverged run) is the stability check's, never float32's floor:
    no floor named from it, no MuJoCo-Warp-float32 note, no NaN printed."""
    from validate import provenance
    from validate.checks.study import ConvergenceStudy
    from validate.render import text
    from validate.results import StudyResults

    dts = (0.025, 0.02, 0.01, 0.005, 0.0025, 0.001)
    floors = tuple(tolerances_float32.float32_fit_floor(1.5, round(1.0 / dt)) for dt in dts)
    coarse = (True, True, *[False] * 4)
    rk4 = next(v for v in VARIANTS if v.key == "rk4_midpoint")
    nan = float("nan")
    # Every finer run diverged (min() over no finite error raised ValueError), the finest
    # diverged below runs at the floor, or a diverged run between floor-level ones.
    cases = {
        (0.46 * 0.025**2, 0.46 * 0.02**2, nan, nan, nan, nan): None,
        (*(0.46 * dt**2 + 3e-6 for dt in dts[:-1]), nan): None,
        (*(0.46 * dt**2 + 3e-6 for dt in dts[:-2]), nan, 3e-6): 0.001,
    }
    for errors, floor_from in cases.items():
        r = study_warp.fit(rk4, errors, dts, floors, coarse)
        assert r.floor_from_dt == floor_from, errors
        study = ConvergenceStudy(
            dts, (r,), max(floors), 1.0, engine="warp", fit_floors_m=floors,
        )  # fmt: skip
        (check,) = convergence.checks_of(study, SimpleNamespace())  # type: ignore[arg-type]
        assert ("float32's floor" in check.detail) is (floor_from is not None), check.detail
        engine = {"engine": "warp", "engine_version": "v", "precision": "float32", "device": "c"}
        env = provenance.environment(model_path)
        shown = text.study(StudyResults("s", "S", "pos", study, (check,), env, engine))
        notes = [line for line in shown.splitlines() if "at float32's floor from" in line]
        assert len(notes) == (floor_from is not None) and "nan" not in "".join(notes), notes
    # The floor the same errors show when finite is still named.
    r = study_warp.fit(rk4, tuple(0.46 * dt**2 + 3e-6 for dt in dts), dts, floors, coarse)
    assert r.floor_from_dt == 0.0025
