"""Each run of a batched rollout reports its own MuJoCo warnings, not the batch's.

simulate_batch runs several integrators in one mujoco.rollout whose threads share MjData;
when any run warns, the runs are made again one by one so each keeps its own warnings.
Here joint damping 1e5 N*m*s/rad at dt = 10 ms: MuJoCo's Euler and implicitfast treat
damping implicitly and stay stable; explicit RK4 (damping / inertia * dt ~ 1e2, far past
its stability limit 2.8) blows up at the first step and warns mjWARN_BADQACC.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from validate.engines import mujoco_sim

Q0 = np.array([-0.72273425, 1.4454685])  # Example 3A's start, theta2 >= 0 [rad]


@pytest.fixture(scope="module")
def damped(model_path) -> mujoco.MjModel:
    text = model_path.read_text("utf-8")
    assert 'damping="0"' in text
    return mujoco.MjModel.from_xml_string(text.replace('damping="0"', 'damping="1e5"'))


def _batch(model: mujoco.MjModel, names: tuple[str, ...]) -> tuple[mujoco_sim.Rollout, ...]:
    ctrl = np.zeros((len(names), 100, model.nu))
    return mujoco_sim.simulate_batch(model, Q0, np.zeros(2), ctrl, dt=0.01, integrators=names)


def test_only_the_run_that_warned_reports_it(damped) -> None:
    names = ("euler", "rk4", "implicitfast")
    runs = dict(zip(names, _batch(damped, names), strict=True))
    assert any("mjWARN_BADQACC" in w for w in runs["rk4"].warnings), runs["rk4"].warnings
    assert runs["euler"].warnings == () and runs["implicitfast"].warnings == ()


def test_a_batch_that_warned_computes_what_single_runs_do(damped) -> None:
    names = ("implicitfast", "rk4")
    for name, run in zip(names, _batch(damped, names), strict=True):
        one = mujoco_sim.simulate(
            damped, Q0, np.zeros(2), np.zeros((100, damped.nu)), dt=0.01, integrator=name
        )
        assert np.array_equal(run.qpos, one.qpos, equal_nan=True), name
        assert run.warnings == one.warnings, name


def test_a_quiet_batch_reports_no_warnings(model_path) -> None:
    model = mujoco.MjModel.from_xml_path(str(model_path))
    runs = _batch(model, ("euler", "rk4"))
    assert [r.warnings for r in runs] == [(), ()]


def test_warnings_are_not_shared_whatever_the_order(damped) -> None:
    """The warning run first or last: the quiet runs stay quiet."""
    for names in (("rk4", "euler", "euler"), ("euler", "euler", "rk4")):
        for name, run in zip(names, _batch(damped, names), strict=True):
            assert bool(run.warnings) == (name == "rk4"), (names, name, run.warnings)
