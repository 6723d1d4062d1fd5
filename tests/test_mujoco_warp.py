"""MuJoCo Warp (the optional `warp` extra) against MuJoCo C on the same arm.

Marked `warp` and skipped without the extra; short runs (a few hundred steps). The first
use in a process compiles Warp's kernels (about 20 s), cached on disk afterwards. The
bounds are float32's, derived before the runs (validate.checks.tolerances).
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import math

import numpy as np
import pytest

from validate.__main__ import main
from validate.arm import closed_form
from validate.checks import tolerances, tolerances_float32
from validate.checks.torques import parts_scale
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim, native
from validate.engines import mujoco_warp as warp_engine
from validate.task import plan
from validate.task.scenario import default_model_path, load_named

needs_warp = pytest.mark.skipif(
    not warp_engine.available(), reason=f"needs the warp extra: {warp_engine.INSTALL}"
)
STEPS = 300


@pytest.fixture(scope="module", name="setup")
def _setup():  # type: ignore[no-untyped-def]
    sc = load_named("example3a")
    model = mujoco_arm.load(default_model_path())
    facts = mujoco_arm.facts(model)
    run_plan = plan.build(sc.path, facts.arm, elbow=sc.elbow, dt=sc.dt)
    return sc, model, facts, run_plan


@pytest.mark.warp
@needs_warp
def test_held_control_rollout_follows_mujoco_c(setup) -> None:  # type: ignore[no-untyped-def]
    sc, model, _, run_plan = setup
    s = run_plan.states
    ctrl = mujoco_arm.controls(model, run_plan.controls.ctrl[:STEPS])
    args = (model, s.theta[0], s.omega[0], ctrl)
    ours = warp_engine.simulate(*args, dt=sc.dt, integrator="rk4")
    theirs = mujoco_sim.simulate(*args, dt=sc.dt, integrator="rk4")
    assert ours.stable and ours.qpos.shape == theirs.qpos.shape == (STEPS + 1, 2)
    # Worst case of float32 round-off of the state, one rounding a step, ten-fold margin.
    scale = float(np.abs(theirs.qpos).max())
    bound = (
        tolerances.ROUNDOFF_STEPS_FACTOR * STEPS * tolerances_float32.FLOAT32_UNIT_ROUNDOFF * scale
    )
    assert np.abs(ours.qpos - theirs.qpos).max() <= bound
    assert np.allclose(ours.t, theirs.t, rtol=1e-12, atol=0)


@pytest.mark.warp
@needs_warp
def test_batched_worlds_are_the_single_runs(setup) -> None:  # type: ignore[no-untyped-def]
    sc, model, _, run_plan = setup
    s = run_plan.states
    ctrl = mujoco_arm.controls(model, run_plan.controls.ctrl[:50])
    batch = np.stack([ctrl, 0.5 * ctrl])
    runs = warp_engine.simulate_batch(
        model, s.theta[0], s.omega[0], batch, dt=sc.dt, integrator="rk4"
    )
    single = warp_engine.simulate(
        model, s.theta[0], s.omega[0], batch[1], dt=sc.dt, integrator="rk4"
    )
    assert len(runs) == 2
    assert np.array_equal(runs[1].qpos, single.qpos)
    assert not np.array_equal(runs[0].qpos, runs[1].qpos)


@pytest.mark.warp
@needs_warp
def test_timesteps_as_worlds_are_the_single_runs(setup) -> None:  # type: ignore[no-untyped-def]
    sc, model, facts, _ = setup
    dts = (sc.dt, sc.dt / 2)
    ctrls = [
        mujoco_arm.controls(
            model, plan.midpoint_controls(sc.path, facts.arm, elbow=sc.elbow, dt=dt).ctrl[:n]
        )
        for dt, n in zip(dts, (40, 80), strict=True)
    ]
    s = plan.build(sc.path, facts.arm, elbow=sc.elbow, dt=sc.dt).states
    runs = warp_engine.simulate_refined(
        model, s.theta[0], s.omega[0], ctrls, dts=dts, integrator="rk4"
    )
    single = warp_engine.simulate(
        model, s.theta[0], s.omega[0], ctrls[1], dt=dts[1], integrator="rk4"
    )
    assert [len(r.t) for r in runs] == [41, 81]
    assert np.array_equal(runs[1].qpos, single.qpos)
    # Both reach t = 40 ms at nearly the same state (second order: a few ppm of a rad).
    assert np.abs(runs[0].qpos[-1] - runs[1].qpos[-1]).max() < 1e-5


@pytest.mark.warp
@needs_warp
def test_inverse_agrees_with_mj_inverse_in_float32(setup) -> None:  # type: ignore[no-untyped-def]
    _, model, facts, run_plan = setup
    s = run_plan.states
    q, qd, qdd = s.theta[:STEPS], s.omega[:STEPS], s.alpha[:STEPS]
    ours = warp_engine.inverse(model, q, qd, qdd)
    theirs = mujoco_model.inverse(model, q, qd, qdd).tau

    tol = tolerances_float32.float32_torque_tolerance(
        parts_scale(closed_form.torques(q, qd, qdd, facts.arm))
    )
    assert np.abs(ours - theirs).max() <= tol.value


@pytest.mark.warp
@needs_warp
def test_info_names_float32_and_the_device() -> None:
    found = warp_engine.info()
    assert (found.engine, found.precision) == ("warp", "float32")
    assert found.device == "cpu" or found.device.startswith("cuda")
    # The installed pair, as the provenance of every Warp run records it.
    installed = importlib.metadata.version("mujoco-warp"), importlib.metadata.version("warp-lang")
    assert found.version == "mujoco-warp {}, warp-lang {}".format(*installed)


@pytest.mark.warp
@needs_warp
def test_warp_says_nothing_on_stderr_without_a_gpu() -> None:
    # Warp's native library reports a missing CUDA driver on file descriptor 2, below
    # Python's sys.stderr: only a fresh process shows whether the harness holds it.
    import subprocess
    import sys

    code = "from validate.engines import mujoco_warp as w; print(w.info().device)"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert done.stderr == "", done.stderr
    assert done.stdout.strip() == warp_engine.info().device


def test_native_stderr_is_held_unless_the_call_fails(capfd) -> None:
    # What Warp's native library writes on fd 2 is held back; if the call fails, the
    # text is shown after all, on the restored stderr. No Warp needed: os.write is native.
    import os

    with native.native_stderr_held():
        os.write(2, b"a note from native code\n")
    assert capfd.readouterr().err == ""
    with pytest.raises(RuntimeError), native.native_stderr_held():
        os.write(2, b"why init failed\n")
        raise RuntimeError("init failed")
    assert capfd.readouterr().err == "why init failed\n"
    with pytest.raises(RuntimeError), native.native_stderr_held(shown_on_error=False):
        os.write(2, b"said by the caller's error\n")
        raise RuntimeError("parse failed")
    assert capfd.readouterr().err == ""


@pytest.mark.parametrize("command", ["example3a", "convergence"])
def test_warp_engine_refused_without_the_extra(monkeypatch, tmp_path, capsys, command) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(warp_engine, "available", lambda: False)
    code = main([command, "--engine", "warp", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "pip install '.[warp]'" in err
    assert list(tmp_path.iterdir()) == []


def _tracking_result(errors: tuple[float, float, float], dt: float = 1e-3, order: int = 2):  # type: ignore[no-untyped-def]
    from validate.checks import tracking as tr
    from validate.checks.verification import Refinement

    differences = (abs(errors[0] - errors[1]), abs(errors[1] - errors[2]))
    r = Refinement("end-effector error", "m", (dt, dt / 2, dt / 4), errors, order, 0.0, 0.0, 6e-6,
                   differences)  # fmt: skip
    summary = tr.Tracking(errors[0], errors[0], errors[0], errors[0], errors[0], r)
    z = np.zeros(3)
    return tr.TrackingError(summary, z, z, z, 0.5)


def test_a_float32_floor_is_named_not_a_physics_mismatch() -> None:
    from validate.checks import tracking as tr

    sc = load_named("example3a")
    tol = tr.tracking_tolerance(sc)
    flat = _tracking_result((2.95e-6, 1.17e-6, 2.89e-6))
    check = tr.tracking(flat, sc, tol=tol, vanishes=True, float32=True)
    assert not check.passed
    assert "below what float32 reaches on this task: about 2.9e-06 m" in check.detail
    assert "looser tolerance" in check.detail and "python -m validate engines" in check.detail
    # float64, or a float32 error that still shrinks: the usual advice, no floor named.
    assert "float32" not in tr.tracking(flat, sc, tol=tol, vanishes=True).detail
    # The run at dt still above the floor, the finer two at it (Warp at dt = 4 ms).
    partial = _tracking_result((9.09e-6, 2.87e-6, 2.93e-6), dt=4e-3)
    detail = tr.tracking(partial, sc, tol=tol, vanishes=False, float32=True).detail
    assert "about 2.9e-06 m" in detail
    assert "no dt meets 1e-06 m on Warp and one below 0.0023 s buys nothing" in detail
    # A tolerance above the floor can be met by a smaller dt: no floor is blamed.
    looser = dataclasses.replace(tol, value=5e-6)
    detail = tr.tracking(partial, sc, tol=looser, vanishes=True, float32=True).detail
    assert "float32" not in detail and "use --dt" in detail
    shrinking = _tracking_result((8e-6, 2e-6, 5e-7))
    detail = tr.tracking(shrinking, sc, tol=tol, vanishes=True, float32=True).detail
    assert "float32" not in detail and "use --dt" in detail


def test_a_floor_is_named_only_where_the_order_and_float32_allow_it() -> None:
    from validate.checks import tracking as tr

    sc = load_named("example3a")
    tol = tr.tracking_tolerance(sc)
    # First order halves a halving: no floor (Warp's Euler at 1 ms, 0.5 ms, 0.25 ms).
    euler = _tracking_result((0.00112, 0.00056, 0.000281), order=1)
    assert tr.float32_floor(euler.summary.refinement, sc) is None
    detail = tr.tracking(euler, sc, tol=tol, vanishes=True, float32=True).detail
    # The dt first order needs (8.9e-7 s) is one the harness refuses: none is advised.
    assert "float32" not in detail and "no accepted dt meets" in detail
    # Flat, but above what the harness attributes to float32 (10 sqrt(N) u X, 5.65e-5 m
    # at dt/4 = 0.25 ms): not its floor, whatever the shape (0.5 mm flat is physics).
    ceiling = tr.float32_ceiling(euler.summary.refinement, sc)
    assert ceiling == pytest.approx(10 * math.sqrt(4000) * 2.0**-24 * 1.5)
    flat = _tracking_result((1.01 * ceiling, ceiling * 1.005, ceiling * 1.01))
    assert tr.float32_floor(flat.summary.refinement, sc) is None
    at_it = _tracking_result((0.99 * ceiling, ceiling * 0.98, ceiling * 0.99))
    assert tr.float32_floor(at_it.summary.refinement, sc) == pytest.approx(0.99 * ceiling)
    offset = _tracking_result((5e-4, 4.9e-4, 5e-4))
    assert "float32" not in tr.tracking(offset, sc, tol=tol, vanishes=False, float32=True).detail
    # Never more than the run's own error: the finer runs grew past it.
    grown = _tracking_result((2.92e-6, 2.0e-5, 4.4e-5))
    assert tr.float32_floor(grown.summary.refinement, sc) == 2.92e-6
    # A diverged rerun is the stability check's.
    nan = _tracking_result((2.95e-6, float("nan"), 2.89e-6))
    assert tr.float32_floor(nan.summary.refinement, sc) is None


def test_float32_tolerances_follow_from_the_unit_roundoff() -> None:
    tol = tolerances_float32.float32_torque_tolerance(100.0)
    assert tol.value == pytest.approx(1e-9 + 10 * 1000 * 2.0**-24 * 100.0)
    assert "2^-24" in tol.reason
    assert tolerances_float32.float32_state_floor(2.0, 400) == pytest.approx(20 * 2.0**-24 * 2.0)
