"""The convergence study: observed orders of every variant, the fit and its round-off
floor, the batched and continuous-time runs, and the `convergence` command."""

from __future__ import annotations

import json
import tomllib

import mujoco
import numpy as np
import pytest
from helpers import ROOT

from validate import pipeline
from validate.__main__ import main
from validate.checks import convergence, tolerances
from validate.checks.check import CheckId, convergence_order_id, find
from validate.engines import mujoco_arm, mujoco_sim, reference_rk4
from validate.outputs import PAGE_MARKER
from validate.task import plan, trajectory

ORDER_CHECKS = [convergence_order_id(v.label) for v in convergence.VARIANTS]
# The full study's round-off floor on Example 3A: 10 N eps X, N = 4000 steps of 0.25 ms on
# coordinates up to X = 1.5 m (1.3e-11 m); the quick study's, N = 1000, is a quarter of it.
FLOOR = tolerances.roundoff_floor(1.5, 4000)


@pytest.fixture(scope="module")
def setup(example3a, model_path):
    model = mujoco_arm.load(model_path)
    arm = mujoco_arm.facts(model).arm
    path = example3a.path
    start = trajectory.sample(path, arm, elbow="pos", t=[0.0])
    return model, arm, path, start.theta[0], start.omega[0]


@pytest.fixture(scope="module")
def full_study(example3a, model_path):
    """The whole study, as `python -m validate convergence` runs it."""
    return pipeline.convergence_study(example3a, model_path=model_path)


def test_observed_order_is_the_log_log_slope(assert_close) -> None:
    dts = (0.01, 0.005, 0.0025, 0.001)
    order, fitted, residual = convergence.observed_order(
        dts, tuple(3.0 * np.array(dts) ** 2), floor=FLOOR
    )
    assert_close(order, 2.0, atol=1e-12, rtol=0, msg="slope of an exact power law")
    assert fitted == (True,) * 4 and residual < 1e-12


def test_fit_leaves_out_the_round_off_floor() -> None:
    dts = (0.02, 0.01, 0.005, 0.0025, 0.001, 0.0005)
    errors = (1.6e-7, 1e-8, 6.25e-10, 3.9e-11, 9e-13, 1.1e-13)
    order, fitted, _ = convergence.observed_order(dts, errors, floor=FLOOR)
    assert fitted == (True, True, True, True, False, False)
    assert abs(order - 4.0) < 0.02
    # Three points above the floor are fewer than MIN_FIT_POINTS = 4.
    too_few, _, _ = convergence.observed_order(
        dts, (1.6e-7, 1e-8, 6e-10, 1e-12, 1e-13, 1e-13), floor=FLOOR
    )
    assert np.isnan(too_few)


def test_batched_rollout_equals_one_run_at_a_time(setup) -> None:
    """The same computation on two paths (one rollout of several models, or one each)."""
    model, arm, path, q0, qd0 = setup
    controls = plan.midpoint_controls(path, arm, elbow="pos", dt=0.01)
    names = ("euler", "implicitfast", "rk4")
    batch = mujoco_sim.simulate_batch(
        model, q0, qd0, np.stack([controls.ctrl] * 3), dt=0.01, integrators=names
    )
    for name, run in zip(names, batch, strict=True):
        one = mujoco_sim.simulate(model, q0, qd0, controls.ctrl, dt=0.01, integrator=name)
        assert np.array_equal(run.qpos, one.qpos), name
        assert np.array_equal(run.site, one.site), name


def test_mujoco_rk4_with_callback_is_the_reference_rk4(setup, assert_close) -> None:
    """Both are classical RK4 over the same accelerations: equal to round-off."""
    model, arm, path, q0, qd0 = setup
    dt = 0.005
    stages = plan.stage_torques(path, arm, elbow="pos", t_grid=plan.step_grid(path, dt))
    by_callback = mujoco_sim.simulate_stage_torques(model, q0, qd0, *stages, dt=dt)
    by_harness = reference_rk4.reference_rk4(reference_rk4.ForwardDynamics(model), q0, qd0,
                                           *stages, dt=dt)  # fmt: skip
    assert_close(by_callback.qpos, by_harness, atol=1e-13, rtol=0, msg="two RK4s")
    assert mujoco.get_mjcb_control() is None, "mjcb_control left installed"


def test_callback_is_cleared_when_a_step_fails(setup, monkeypatch) -> None:
    model, arm, path, q0, qd0 = setup
    stages = plan.stage_torques(path, arm, elbow="pos", t_grid=plan.step_grid(path, 0.01))

    def broken(m, d):
        raise RuntimeError("step failed")

    monkeypatch.setattr(mujoco, "mj_step", broken)
    with pytest.raises(RuntimeError, match="step failed"):
        mujoco_sim.simulate_stage_torques(model, q0, qd0, *stages, dt=0.01)
    assert mujoco.get_mjcb_control() is None


def test_the_wrong_side_at_the_switch_costs_three_orders(setup) -> None:
    """A last stage that took the next step's (right-sided) torque at the switch time."""
    model, arm, path, q0, qd0 = setup
    dts = (0.02, 0.01, 0.005, 0.0025)  # MIN_FIT_POINTS of them
    errors = []
    for dt in dts:
        t_grid = plan.step_grid(path, dt)
        start, mid, end = plan.stage_torques(path, arm, elbow="pos", t_grid=t_grid)
        wrong_end = np.concatenate([start[1:], end[-1:]])
        run = mujoco_sim.simulate_stage_torques(model, q0, qd0, start, mid, wrong_end, dt=dt)
        errors.append(float(np.linalg.norm(run.site - path.sample(t_grid).p, axis=1).max()))
    order, _, _ = convergence.observed_order(dts, tuple(errors), floor=FLOOR)
    assert abs(order - 1.0) < 0.15, order


@pytest.mark.parametrize("name", [*ORDER_CHECKS, CheckId.CONTINUOUS_TIME])
def test_example3a_convergence_checks_pass(example3a_results, name) -> None:
    c = find(example3a_results.checks, name)
    assert c.passed, f"{name}: {c.value} > {c.tolerance}; {c.detail}"
    tol = tolerances.ORDER
    if name == CheckId.CONTINUOUS_TIME:  # 1 m of path, coordinates up to 1.5 m, 1000 steps
        tol = tolerances.continuous_time_tolerance(1.0, 1.5, 1000)
    assert (c.tolerance, c.unit, c.reason) == (tol.value, tol.unit, tol.reason)


@pytest.mark.slow
def test_full_study_orders(full_study) -> None:
    """All eight timesteps: each variant's observed order within 0.15 of theory's."""
    s = full_study.study
    assert s.dts == convergence.STEP_FRACTIONS  # shares of Example 3A's 1 s
    assert s.roundoff_floor_m == FLOOR
    expected = {"euler": 1, "implicitfast": 1, "rk4_start": 1, "rk4_midpoint": 2,
                "rk4_mjcb_control": 4, "reference_rk4": 4}  # fmt: skip
    for key, order in expected.items():
        r = s.result(key)
        assert abs(r.observed_order - order) <= 0.15, (key, r.observed_order, r.errors)
    for key in convergence.CONTINUOUS_TIME:
        # The three smallest steps sit on the round-off floor and are left out of the fit.
        assert s.result(key).fitted == (True,) * 5 + (False,) * 3
        assert s.error_at(key, 0.001) <= 1e-9
    for key in set(expected) - set(convergence.CONTINUOUS_TIME):
        # 25 and 20 ms serve the fourth-order fits only.
        assert s.result(key).fitted == (False,) * 2 + (True,) * 6
    # Held at the start: first order, and worse than Euler held at midpoints.
    assert s.error_at("rk4_start", 0.001) > s.error_at("euler", 0.001)
    assert full_study.passed, [c.detail for c in full_study.checks if not c.passed]


@pytest.mark.slow
def test_wrong_model_fails_the_orders(example3a, mutant) -> None:
    """Torques of the book's arm on an arm with 1e-4 kg*m^2 on m2: the errors stop falling."""
    model = mutant(('mass="4.535" diaginertia="1e-12 1e-12 1e-12"',
                    'mass="4.535" diaginertia="1e-4 1e-4 1e-4"'))  # fmt: skip
    result = pipeline.convergence_study(example3a, model_path=model)
    failed = {c.name for c in result.checks if not c.passed}
    rk4_midpoint = next(v for v in convergence.VARIANTS if v.key == "rk4_midpoint")
    assert {convergence_order_id(rk4_midpoint.label), CheckId.CONTINUOUS_TIME} <= failed


@pytest.mark.slow
def test_convergence_command(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["convergence", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "PASS: all 9 checks passed" in printed
    assert "observed" in printed and "(8.9e-13)" in printed
    doc = json.loads((out / "convergence.json").read_text())
    assert doc["passed"] is True
    runs = {r["key"]: r for r in doc["convergence"]["runs"]}
    assert set(runs) == {v.key for v in convergence.VARIANTS}
    assert all(len(r["max_error_m"]) == len(convergence.STEP_FRACTIONS) == 8 for r in runs.values())
    assert doc["convergence"]["dts"] == list(convergence.STEP_FRACTIONS)
    explanation = doc["convergence"]["explanation"]
    assert explanation.endswith(".") and explanation.count(". ") == 1, "two sentences"
    # Its page beside the JSON: the verdict, the figure with its slopes, every check.
    page = (out / "convergence.html").read_text("utf-8")
    assert PAGE_MARKER in page and 'id="fig-convergence"' in page and "slope 4" in page
    assert page.count('<tr id="check-') == len(doc["checks"])
    # A second run may replace its own results file and page, never a foreign one.
    assert main(["convergence", "--out", str(out)]) == 0
    foreign = tmp_path / "notes.json"
    foreign.write_text("mine")
    assert main(["convergence", "--json", str(foreign)]) == 2
    assert foreign.read_text() == "mine"
    theirs = tmp_path / "theirs.html"
    theirs.write_text("<p>mine</p>")
    assert main(["convergence", "--json", str(tmp_path / "theirs.json")]) == 2
    assert theirs.read_text() == "<p>mine</p>" and not (tmp_path / "theirs.json").exists()
    assert main(["convergence", "--json", str(tmp_path / "theirs.json"), "--no-report"]) == 0


@pytest.mark.slow
def test_convergence_command_fails_a_damped_model(mutant, tmp_path, capsys) -> None:
    """tests/mutants/mutants.toml's joint damping, through `convergence --model`: every
    variant's errors stop shrinking, so the order checks fail while MuJoCo's warnings and
    the runs' stability pass; one failing check fails the study, and the exit status
    and the FAIL line say so."""
    mutants = tomllib.loads((ROOT / "tests" / "mutants" / "mutants.toml").read_text("utf-8"))
    (damping,) = [m for m in mutants["mutant"] if m["name"] == "joint damping"]
    model = mutant(*(tuple(r) for r in damping["replace"]))
    out = tmp_path / "out"
    assert main(["convergence", "--model", str(model), "--out", str(out)]) == 1
    printed = capsys.readouterr().out
    doc = json.loads((out / "convergence.json").read_text())
    failed = [c["name"] for c in doc["checks"] if not c["passed"]]
    passed = [c["name"] for c in doc["checks"] if c["passed"]]
    assert doc["passed"] is False
    assert set(ORDER_CHECKS) | {CheckId.CONTINUOUS_TIME} <= set(failed)
    assert {CheckId.WARNINGS, CheckId.STABLE} <= set(passed), "some checks still pass"
    verdict = next(line for line in printed.splitlines() if line.startswith(("PASS", "FAIL")))
    assert verdict.startswith(f"FAIL: {len(failed)} of {len(doc['checks'])} checks failed")
    assert all(name in verdict for name in failed), verdict


def test_study_steps_divide_an_oddly_timed_task(example3a) -> None:
    """A 0.125 s move switches at 62.5 ms, which 25, 20, 10, 5 and 1 ms do not divide; the
    study takes shares of its own duration, which do (3.125 to 0.125 ms), and keeps
    Example 3A's exactly."""
    example = example3a
    path = example.path
    unit = convergence.time_unit(path, example.arm)
    expected = (0.025, 0.02, 0.01, 0.005, 0.0025, 0.001)
    assert convergence.study_dts(path, example.dt, unit) == expected
    short = example.with_options(end=(1.5, 0.0625), duration=0.125, dt=0.0005)
    path = short.path
    dts = convergence.study_dts(path, short.dt, convergence.time_unit(path, short.arm))
    assert len(set(dts)) == len(convergence.QUICK_FRACTIONS)
    for h in dts:
        for t in (path.duration, *path.switch_times):
            assert abs(t / h - round(t / h)) < 1e-9, f"{h} s does not divide {t} s"
