"""The model audit judges what a model does on the task, not how its file is written.

The variants are data (tests/variants/audit_by_effect.toml): text replacements on
models/twolink.xml. Each equivalent one is first confirmed to be the book's arm by MuJoCo's
own dynamics around the task (the accelerations it gives the task's torques, and where it
puts the end effector), then must PASS the whole run; each different one is confirmed to
act there, and the model audit must FAIL naming its cause.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate.arm import closed_form
from validate.checks import audit
from validate.engines import mujoco_arm
from validate.task import plan

VARIANTS = tomllib.loads(
    (Path(__file__).parent / "variants" / "audit_by_effect.toml").read_text("utf-8")
)
# Two compiled models are "the same arm" when MuJoCo's accelerations for the same torques
# agree to this share of their largest value: float64 round-off of mj_forward on two
# links is ~1e-15 of it, pseudo-inertias the point-mass limit admits move it by 1e-11 per
# body; every different variant here moves it by more than 1e-6.
SAME_RTOL = 1e-9
N_STATES = 200
_SEED = 7


def _replacements(spec: dict) -> tuple[tuple[str, str], ...]:
    return tuple((old, new) for old, new in spec["replace"])


def _ids(kind: str) -> list[str]:
    return [v["name"] for v in VARIANTS[kind]]


@pytest.fixture(scope="module", name="task")
def _task(example3a, model_path):  # type: ignore[no-untyped-def]
    """The shipped arm on Example 3A, and random states around the task: angles in the
    task's range widened by 0.01 rad, rates up to the task's largest, torques up to its
    largest, for each joint."""
    shipped = mujoco_arm.load(model_path)
    facts = mujoco_arm.facts(shipped)
    s = plan.build(example3a.path, facts.arm, elbow=example3a.elbow, dt=example3a.dt).states
    parts = closed_form.torques(s.theta, s.omega, s.alpha, facts.arm)
    rng = np.random.default_rng(_SEED)
    low, high = s.theta.min(axis=0) - 0.01, s.theta.max(axis=0) + 0.01
    q = rng.uniform(low, high, (N_STATES, 2))
    qd = rng.uniform(-1.0, 1.0, (N_STATES, 2)) * np.abs(s.omega).max(axis=0)
    tau = rng.uniform(-1.0, 1.0, (N_STATES, 2)) * np.abs(parts.total).max(axis=0)
    states = (np.concatenate([s.theta, q]), np.concatenate([s.omega, qd]))
    return shipped, states, np.concatenate([parts.total, tau])


def _motion(model: mujoco.MjModel, q, qd, tau) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's qacc for the torques `tau` and the end effector's (x, y), per state."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mujoco_arm.SITE_NAME)
    ctrl = mujoco_arm.controls(model, tau)
    data = mujoco.MjData(model)
    fresh = mujoco.MjData(model)
    qacc, tip = np.empty((len(q), 2)), np.empty((len(q), 2))
    for k in range(len(q)):
        mujoco.mj_copyData(data, model, fresh)
        data.qpos[:], data.qvel[:], data.ctrl[:] = q[k], qd[k], ctrl[k]
        mujoco.mj_forward(model, data)
        qacc[k], tip[k] = data.qacc, data.site_xpos[site][:2]
    return qacc, tip


def _gap(model: mujoco.MjModel, task) -> float:  # type: ignore[no-untyped-def]
    """How far `model` is from the shipped arm around the task, relative: the larger of
    the accelerations' and the end effector's largest gap over their largest value."""
    shipped, (q, qd), tau = task
    (a0, p0), (a1, p1) = _motion(shipped, q, qd, tau), _motion(model, q, qd, tau)
    return max(
        float(np.abs(a1 - a0).max() / np.abs(a0).max()),
        float(np.abs(p1 - p0).max() / np.abs(p0).max()),
    )


def _audit(model: mujoco.MjModel, example3a) -> audit.Audit:  # type: ignore[no-untyped-def]
    facts = mujoco_arm.facts(model)
    run_plan = plan.build(example3a.path, facts.arm, elbow=example3a.elbow, dt=example3a.dt)
    s = run_plan.states
    parts = closed_form.torques(s.theta, s.omega, s.alpha, facts.arm)
    return audit.audit_model(model, facts, run_plan, parts, example3a.arm)


def test_the_corpus_is_large_enough() -> None:
    assert len(VARIANTS["equivalent"]) >= 60 and len(VARIANTS["different"]) >= 40


@pytest.mark.parametrize("spec", VARIANTS["equivalent"], ids=_ids("equivalent"))
def test_an_equivalent_variant_is_the_book_arm_and_passes(spec, task, mutant, mutant_cli) -> None:
    model = mujoco_arm.load(mutant(*_replacements(spec)))
    assert _gap(model, task) <= SAME_RTOL, "not an equivalent variant: MuJoCo moves it otherwise"
    run = mutant_cli(*_replacements(spec))
    failed = [(c["name"], c["detail"]) for c in run.doc()["checks"] if not c["passed"]]
    assert run.code == 0, f"{spec['name']}: a false FAIL: {failed}"


@pytest.mark.parametrize("spec", VARIANTS["different"], ids=_ids("different"))
def test_a_different_variant_fails_the_audit_naming_its_cause(
    spec, task, mutant, example3a
) -> None:
    model = mujoco_arm.load(mutant(*_replacements(spec)))
    assert _gap(model, task) > SAME_RTOL, "not a different variant: MuJoCo moves it alike"
    found = _audit(model, example3a)
    failed = [c for c in (found.forward, found.assumptions) if not c.passed]
    assert failed, f"{spec['name']}: the audit passed"
    assert any(spec["cause"] in c.detail for c in failed), [c.detail for c in failed]
