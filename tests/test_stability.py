"""A diverging or reset run is a FAIL, not a crash.

MuJoCo resets a diverging run to t = 0 (mjWARN_BADQACC and friends) and calls
mjcb_control at that time; `mujoco.rollout` stops at the warning and repeats the state.
Each such run must fail "simulation: stable" naming the run, the time and MuJoCo's words,
exit 1 without a traceback, write valid JSON (no NaN), and leave nothing half done.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate import app, pipeline
from validate.__main__ import main
from validate.checks import stability, tolerances, verification
from validate.checks.check import CheckId, find
from validate.engines import mujoco_arm, mujoco_sim, reference_rk4
from validate.engines.runs import MAX_STATE_VALUE, Divergence, Rollout, find_divergence
from validate.task import plan, scenario

# Models and a scenario that MuJoCo cannot integrate at some timestep of the run: in the
# convergence study (dt up to 10 ms) or, at --dt 0.01, in the run itself.
DAMPING_1000 = ('damping="0"', 'damping="1000"')
STIFFNESS_1E5 = ('<joint name="joint2"/>', '<joint name="joint2" stiffness="1e5"/>')
# Example 3A scaled to l1 = l2 = 0.01 m: the path and its acceleration shrink by 100 too.
TINY = (
    ('name = "example3a"', 'name = "tiny"'),
    ("l1 = 1.0 ", "l1 = 0.01 "),
    ("l2 = 1.0 ", "l2 = 0.01 "),
    ("start = [1.5, 0.0]", "start = [0.015, 0.0]"),
    ("end = [1.5, 1.0]", "end = [0.015, 0.01]"),
    ("acceleration = 4.0 ", "acceleration = 0.04 "),
)
# A torque [N*m] below mjMAXVAL (a larger control MuJoCo zeroes as bad), whose acceleration
# of the light arm (masses 1e-9 of the book's) is far above it: MuJoCo resets the run.
KICK = 1e6


def _strict_json(text: str) -> dict:
    """The JSON document; NaN or Infinity in it fails the test."""

    def refuse(name: str) -> float:
        raise AssertionError(f"JSON holds {name}")

    return json.loads(text, parse_constant=refuse)


def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _model(tmp: Path, *replacements: tuple[str, str]) -> Path:
    text = scenario.default_model_path().read_text("utf-8")
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp / "model.xml"
    path.write_text(text, "utf-8")
    return path


def _tiny_scenario(tmp: Path) -> Path:
    text = (Path(scenario.__file__).parent / "scenarios" / "example3a.toml").read_text("utf-8")
    for old, new in TINY:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp / "tiny.toml"
    path.write_text(text, "utf-8")
    return path


@pytest.fixture(scope="module")
def diverging(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[int, str, str, dict]]:
    """Each diverging case through the CLI in-process, once: exit, stdout, stderr, JSON."""
    done = {}
    cases = {
        "damping 1000": (DAMPING_1000, ["--no-report"]),
        "stiffness 1e5": (STIFFNESS_1E5, ["--no-report"]),
        # The run and its reruns diverge too; the page is drawn from NaN states.
        "stiffness 1e5 at dt = 10 ms": (STIFFNESS_1E5, ["--dt", "0.01"]),
    }
    for name, (replacement, options) in cases.items():
        tmp = tmp_path_factory.mktemp("diverging")
        model = _model(tmp, replacement)
        code, out, err = _cli(["example3a", "--model", str(model), "--out", str(tmp), *options])
        doc = _strict_json((tmp / "example3a.json").read_text("utf-8"))
        done[name] = (code, out, err, doc)
    return done


CASES = ["damping 1000", "stiffness 1e5", "stiffness 1e5 at dt = 10 ms"]


@pytest.mark.parametrize("case", CASES)
def test_a_diverging_model_fails_the_stability_check(diverging, case) -> None:
    code, out, err, doc = diverging[case]
    assert code == 1, (case, err)
    assert err == "" and "Traceback" not in out
    check = next(c for c in doc["checks"] if c["name"] == CheckId.STABLE)
    assert check["passed"] is False and check["value"] >= 1 and check["tolerance"] == 0
    assert "went wrong in the step from t = " in check["detail"]
    assert "Nan, Inf or huge value in" in check["detail"], "MuJoCo's warning text"
    assert "simulation: stable" in out.split("FAIL: ")[-1]


def test_a_diverging_run_fails_every_check_that_reads_it(diverging) -> None:
    """At dt = 10 ms the run itself diverges: its NaN states fail, and become null."""
    _, _, _, doc = diverging["stiffness 1e5 at dt = 10 ms"]
    checks = {c["name"]: c for c in doc["checks"]}
    detail = checks[CheckId.STABLE]["detail"]
    assert "the run (rk4, dt = 0.01 s) went wrong" in detail
    assert "the rerun at dt = 0.005 s went wrong" in detail
    for name in (CheckId.TRACKING, CheckId.TRACKING_ORDER, CheckId.TRACKING_VANISHES,
                 CheckId.ENERGY_MUJOCO, CheckId.ENERGY_ORDER, CheckId.ENERGY_VANISHES):  # fmt: skip
        assert checks[name]["passed"] is False, name
        assert checks[name]["value"] is None, (name, checks[name]["value"])
    assert None in [row[0] for row in doc["series"]["p_sim"]], "NaN states are null"


def test_a_tiny_arm_is_refused_through_a_subprocess_and_leaves_no_model(tmp_path) -> None:
    """l1 = l2 = 0.01 m in 1 s, the model generated: sqrt(g / (l1 + l2)) T = 22, the book's
    move in 10 s at 1/100 of its size, whose open loop grows round-off by e^22 past any
    bound the convergence study holds it to. It used to run and diverge at dt = 25 ms;
    now it is refused before the run (exit 2, one line naming the growth), and the model
    it would have generated is not left behind."""
    toml = _tiny_scenario(tmp_path)
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "run", str(toml), "--out", str(out), "--dt", "0.025"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stdout
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1, proc.stderr
    assert "open-loop error grows x e^22.1 over 1 s" in proc.stderr, proc.stderr
    assert not out.exists() or list(out.iterdir()) == []


def test_a_run_stopped_by_an_error_removes_the_model_it_generated(tmp_path, monkeypatch) -> None:
    """No half state: an exception other than a refusal also leaves no generated model."""

    def broken(*_args, **_kwargs):
        raise RuntimeError("stopped")

    monkeypatch.setattr(pipeline, "run", broken)
    # Example 3A's scenario (the tiny arm is now refused before the run, see above).
    base = scenario.load_named("example3a")
    options = dict(model=None, elbow=None, dt=None, integrator=None, out=tmp_path / "out",
                   json_path=None, report=False, command="test", generate=True)  # fmt: skip
    with pytest.raises(RuntimeError, match="stopped"):
        app.run_scenario(base, **options)
    assert not (tmp_path / "out" / "example3a.xml").exists()
    assert not (tmp_path / "out" / "example3a.json").exists()


def test_example3a_is_stable(example3a_results) -> None:
    c = find(example3a_results.checks, CheckId.STABLE)
    assert c.passed and c.value == 0, c.detail
    assert (c.tolerance, c.unit, c.reason) == (
        tolerances.STABLE.value, tolerances.STABLE.unit, tolerances.STABLE.reason,
    )  # fmt: skip
    # The run, its two reruns and the study's six variants at its four timesteps.
    # The run, its reruns at dt/2 and dt/4, and the quick study's 6 variants at 6 steps.
    assert c.detail == "all 39 runs went through without a reset or a non-finite state"


# --- the engines: a reset is recorded, never raised --------------------------------------


@pytest.fixture(scope="module")
def setup(tmp_path_factory: pytest.TempPathFactory):
    """The arm with masses of 1e-9 of the book's, at rest, no torque: a torque of KICK in
    one step makes an acceleration far above mjMAXVAL, which MuJoCo resets."""
    light_masses = (('mass="2.268"', 'mass="2.268e-9"'), ('mass="4.535"', 'mass="4.535e-9"'))
    light = _model(tmp_path_factory.mktemp("light"), *light_masses)
    model = mujoco_arm.load(light)
    n, dt = 20, 0.01
    zero = np.zeros((n, 2))
    return model, (zero, zero, zero), np.array([-0.7, 1.4]), np.zeros(2), dt


@pytest.mark.parametrize("step", [5, 0])
def test_stage_torques_survive_a_reset(setup, step) -> None:
    """A torque of 1e300 N*m in step k: MuJoCo resets and calls mjcb_control at t = 0."""
    model, (tau_start, tau_mid, tau_end), q0, qd0, dt = setup
    tau_start = tau_start.copy()
    tau_start[step] = KICK
    previous = lambda m, d: None  # noqa: E731  (a caller's own callback, put back after)
    mujoco.set_mjcb_control(previous)
    try:
        run = mujoco_sim.simulate_stage_torques(model, q0, qd0, tau_start, tau_mid, tau_end, dt=dt)
        assert mujoco.get_mjcb_control() is previous, "the caller's callback is put back"
    finally:
        mujoco.set_mjcb_control(None)
    d = run.divergence
    assert d is not None and not run.stable
    assert d.step == step + 1 and d.t == pytest.approx(step * dt, abs=1e-12)
    assert "MuJoCo reset the state" in d.how
    assert any("QACC" in w for w in d.warnings), d.warnings
    assert np.isfinite(run.qpos[: step + 1]).all() and np.isnan(run.qpos[step + 1 :]).all()
    assert np.isnan(run.site[step + 1 :]).all()


def test_stage_torques_survive_a_diverging_model(tmp_path) -> None:
    """Stiffness 1e5 on joint 2 at dt = 10 ms: MuJoCo's own divergence, not a torque's."""
    sc = scenario.load_named("example3a")
    model = mujoco_arm.load(_model(tmp_path, STIFFNESS_1E5))
    arm, dt = mujoco_arm.facts(model).arm, 0.01
    stages = plan.stage_torques(sc.path, arm, elbow="pos", t_grid=plan.step_grid(sc.path, dt))
    start = plan.build(sc.path, arm, elbow="pos", dt=dt).states
    run = mujoco_sim.simulate_stage_torques(model, start.theta[0], start.omega[0], *stages, dt=dt)
    assert run.divergence is not None and "mjcb_control at t = 0 s" in run.divergence.how
    assert mujoco.get_mjcb_control() is None


@pytest.mark.parametrize("step", [5, 0])
def test_rollout_through_a_reset(setup, step) -> None:
    """mujoco.rollout stops at the warning and repeats the reset state: found either way."""
    model, (_, tau_mid, _), q0, qd0, dt = setup
    ctrl = tau_mid.copy()
    ctrl[step] = KICK
    run = mujoco_sim.simulate(model, q0, qd0, ctrl, dt=dt, integrator="rk4")
    d = run.divergence
    assert d is not None and d.step == step + 1
    assert d.t == pytest.approx(step * dt, abs=1e-12)
    assert any("QACC" in w for w in d.warnings)
    assert np.isnan(run.t[step + 1 :]).all() and np.isfinite(run.t[: step + 1]).all()


def test_reference_rk4_stops_at_its_first_unusable_state(setup) -> None:
    model, (tau_start, tau_mid, tau_end), q0, qd0, dt = setup
    tau_mid = tau_mid.copy()
    tau_mid[5] = KICK
    run = reference_rk4.reference_rollout(model, q0, qd0, tau_start, tau_mid, tau_end, dt=dt)
    assert run.divergence is not None and run.divergence.step == 6
    assert np.isnan(run.qpos[6:]).all() and np.isfinite(run.qpos[:6]).all()


# --- find_divergence on plain arrays ------------------------------------------------------


def _rows(n: int = 5, dt: float = 0.1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = dt * np.arange(n + 1)
    q = np.column_stack([t, -t])
    return t, q, 2 * q


def test_a_clean_run_has_no_divergence() -> None:
    assert find_divergence(*_rows()) is None


def test_time_going_back_is_a_reset() -> None:
    t, q, qd = _rows()
    t[3:] = 0.1  # reset at the step from t[2] = 0.2, then the rollout repeats its state
    d = find_divergence(t, q, qd, ("mjWARN_BADQACC (1x)",))
    assert d is not None and (d.step, d.t) == (3, pytest.approx(0.2))
    assert "time went back" in d.how


def test_a_reset_in_the_first_step_is_found_by_the_repeated_state() -> None:
    t, q, qd = _rows()
    t[1:], q[1:], qd[1:] = t[1], q[1] + 1, qd[1]
    said = ("mjWARN_BADQACC (1x)", "Nan, Inf or huge value in QACC at DOF 0. Time = 0.0000.")
    d = find_divergence(t, q, qd, said)
    assert d is not None and (d.step, d.t) == (1, 0.0)


def test_states_at_mjmaxval_pass_just_above_fail() -> None:
    """MuJoCo's own bound (mju_isBad): the edge passes, the next float above fails."""
    t, q, qd = _rows()
    q[2, 0] = MAX_STATE_VALUE
    assert find_divergence(t, q, qd) is None
    q[2, 0] = np.nextafter(MAX_STATE_VALUE, math.inf)
    d = find_divergence(t, q, qd)
    assert d is not None and d.step == 2 and "mjMAXVAL" in d.how


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_state_is_a_divergence(bad) -> None:
    t, q, qd = _rows()
    qd[4, 1] = bad
    d = find_divergence(t, q, qd)
    assert d is not None and d.step == 4


def test_a_batch_neighbours_warning_text_is_left_out() -> None:
    t, q, qd = _rows(dt=0.01)
    t[4:] = 0.01
    ours = "Nan, Inf or huge value in QACC at DOF 0. The simulation is unstable. Time = 0.0300."
    theirs = "Nan, Inf or huge value in QACC at DOF 1. The simulation is unstable. Time = 0.0400."
    d = find_divergence(t, q, qd, ("mjWARN_BADQACC (1x)", theirs, ours))
    assert d is not None and d.warnings == (ours,)


def test_a_warning_alone_is_not_this_runs_divergence() -> None:
    """A batch shares its warnings; a run whose every row is usable went through."""
    assert find_divergence(*_rows(), ("mjWARN_BADQACC (1x)",)) is None


def test_a_rollout_holds_nan_from_its_divergence_on() -> None:
    t, q, qd = _rows()
    t[3:] = 0.1
    run = Rollout(t=t, qpos=q, qvel=qd, site=q.copy(), warnings=())
    assert run.divergence is not None and run.divergence.step == 3
    assert np.isnan(run.site[3:]).all() and np.isfinite(run.site[:3]).all()
    assert np.isfinite(t).all(), "the caller's arrays are left as given"


# --- the check and its neighbours on NaN ----------------------------------------------------


def test_no_unstable_run_passes_one_fails() -> None:
    """Tolerance 0 runs: just inside (0) passes, just outside (1) fails."""
    ok = stability.simulation_stable([("a", None), ("b", None)])
    assert ok.passed and ok.value == 0 and ok.name == CheckId.STABLE
    d = Divergence(7, 0.06, "MuJoCo reset the state", ("Nan, Inf or huge value in QACC.",))
    bad = stability.simulation_stable([("a", None), ("the rerun at dt = 0.5 ms", d)])
    assert not bad.passed and bad.value == 1
    assert bad.detail.startswith("1 of 2 runs unstable: the rerun at dt = 0.5 ms went wrong")
    assert "t = 0.06 s (step 7)" in bad.detail and "Nan, Inf or huge value in QACC" in bad.detail


def test_a_non_finite_refinement_fails_its_order_check() -> None:
    """NaN errors are not 'differences at round-off', which would pass."""
    e = np.ones((4, 2))
    nan = np.full((4, 2), np.nan)
    r = verification.refine((e, nan, nan), quantity="end-effector error", unit="m",
                            dts=(0.01, 0.005, 0.0025), expected_order=2, floor=1e-12)  # fmt: skip
    assert not r.at_roundoff
    order = verification.order_check(CheckId.TRACKING_ORDER, r)
    assert not order.passed and "non-finite" in order.detail
    assert not verification.vanishes_check(CheckId.TRACKING_VANISHES, r).passed
