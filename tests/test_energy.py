"""Energy balance: the joint torques' work against the change of kinetic plus potential
energy, by the point-mass formulas and by MuJoCo; its fourth order under RK4; and runs
that must fail it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from validate.arrays import MAX_ROWS
from validate.checks import energy, tolerances
from validate.checks.check import CheckId, find
from validate.engines import mujoco_arm, mujoco_model, mujoco_sim
from validate.task import plan, trajectory

NAMES = (CheckId.ENERGY_MUJOCO, CheckId.ENERGY_POINT_MASS)


def test_point_mass_energy_is_mujocos(book_arm, model_path, assert_close) -> None:
    """Random states: the formulas and mjENBL_ENERGY agree but for the pseudo-inertias."""
    rng = np.random.default_rng(7)
    theta, omega = rng.uniform(-np.pi, np.pi, (200, 2)), rng.uniform(-3, 3, (200, 2))
    ours = energy.point_mass_energy(theta, omega, book_arm)
    mj = mujoco_model.energies(mujoco_arm.load(model_path), theta, omega)
    # 1e-12 kg*m^2 on each body: kinetic energy 0.5 * 3e-12 * |omega|^2 <= 6e-11 J.
    assert_close(ours[:, 0], mj[:, 1], atol=1e-10, rtol=0, msg="kinetic energy")
    assert_close(ours[:, 1], mj[:, 0], atol=1e-12, rtol=0, msg="potential energy")


def test_point_mass_energy_by_hand(book_arm, assert_close) -> None:
    """Arm straight along +y at rest: V = g (m1 l1 + m2 (l1 + l2)); spinning joint 1 at
    1 rad/s: K = (m1 l1^2 + m2 (l1 + l2)^2) / 2."""
    l1, l2, m1, m2, g = book_arm.l1, book_arm.l2, book_arm.m1, book_arm.m2, book_arm.g
    up = np.array([[np.pi / 2, 0.0]])
    still = energy.point_mass_energy(up, np.zeros((1, 2)), book_arm)[0]
    V = g * (m1 * l1 + m2 * (l1 + l2))
    assert_close(still, [0.0, V], atol=1e-13, rtol=0, msg="V at rest")
    spin = energy.point_mass_energy(up, np.array([[1.0, 0.0]]), book_arm)[0]
    K = 0.5 * (m1 * l1**2 + m2 * (l1 + l2) ** 2)
    assert_close(spin[0], K, atol=1e-13, rtol=0, msg="K spinning")


def test_work_of_held_torques_is_exact() -> None:
    ctrl = np.array([[2.0, -1.0], [0.5, 3.0]])
    # Binary fractions: every product and sum below is exact in float64.
    theta = np.array([[0.0, 0.0], [0.5, 0.25], [1.5, 0.75]])
    w = energy.work_of_held_torques(ctrl, theta)
    assert w.tolist() == [0.0, 2.0 * 0.5 - 1.0 * 0.25, 0.75 + 0.5 * 1.0 + 3.0 * 0.5]
    with pytest.raises(ValueError, match="shape"):
        energy.work_of_held_torques(ctrl, theta[:2])


@pytest.mark.parametrize("name", NAMES)
def test_example3a_energy_balance_passes(example3a_results, name, assert_close) -> None:
    c = find(example3a_results.checks, name)
    assert c.unit == "J" and c.passed, f"{name}: {c.value} > {c.tolerance}; {c.detail}"
    # RK4 with held torques is fourth order: 1.8e-11 J at 1 ms, W up to 62 J.
    assert 1e-11 < c.value < 3e-11, c.value
    work = np.array(example3a_results.to_dict()["energy"]["series"]["work"])
    bound = tolerances.energy_tolerance(float(np.abs(work).max()), len(work) - 1)
    assert_close(c.tolerance, bound.value, atol=0, rtol=0, msg="bound from the run's work")
    scale, eps = np.abs(work).max(), 2.220446049250313e-16
    assert_close(bound.value, 1e-6 * scale + 10 * 1000 * eps * scale, atol=0, rtol=1e-15,
                 msg="1e-6 max|W| + the round-off of 1000 steps")  # fmt: skip


def _run(example3a, model_path, dt: float, integrator: str):
    """(model, rollout, held controls) of Example 3A at dt."""
    model = mujoco_arm.load(model_path)
    arm = mujoco_arm.facts(model).arm
    path = example3a.path
    start = trajectory.sample(path, arm, elbow="pos", t=[0.0])
    controls = plan.midpoint_controls(path, arm, elbow="pos", dt=dt)
    run = mujoco_sim.simulate(model, start.theta[0], start.omega[0], controls.ctrl, dt=dt,
                                 integrator=integrator)  # fmt: skip
    return model, run, controls.ctrl


def _balance(example3a, book_arm, model_path, dt: float, integrator: str) -> energy.EnergyBalance:
    model, run, ctrl = _run(example3a, model_path, dt, integrator)
    mj = mujoco_model.energies(model, run.qpos, run.qvel)
    return energy.balance(run.t, run.qpos, run.qvel, ctrl, arm=book_arm, mujoco_energy=mj)


@pytest.mark.parametrize("every", [2, 4])
def test_a_rerun_thinned_to_the_runs_states_is_its_full_balance_at_them(
    example3a, book_arm, model_path, every
) -> None:
    """EnergyStage computes a rerun's energies only at every k-th state (its work from all
    steps): each kept value is the full balance's, bit for bit, so the JSON is unchanged."""
    model, run, ctrl = _run(example3a, model_path, 0.005 / every, "rk4")
    every_state = mujoco_model.energies(model, run.qpos, run.qvel)
    full = energy.balance(run.t, run.qpos, run.qvel, ctrl, arm=book_arm, mujoco_energy=every_state)
    mj = mujoco_model.energies(model, run.qpos[::every], run.qvel[::every])
    thinned = energy.balance(run.t, run.qpos, run.qvel, ctrl, arm=book_arm, mujoco_energy=mj,
                             every=every)  # fmt: skip
    assert len(thinned.t) == len(run.t[::every]) == 201
    for name, kept in thinned.arrays().items():
        assert np.array_equal(kept, full.arrays()[name][::every]), name
    # The work sums every step: the kept states alone (held torques every k-th) differ.
    assert not np.array_equal(
        thinned.work, energy.work_of_held_torques(ctrl[::every], run.qpos[::every])
    )


@pytest.mark.parametrize(("integrator", "order"), [("rk4", 4), ("euler", 1)])
def test_residual_has_the_integrators_order(example3a, book_arm, model_path, integrator, order):
    """Halving dt divides the residual by 2^order: the held torque makes each step smooth."""
    coarse, fine = (
        _balance(example3a, book_arm, model_path, dt, integrator) for dt in (0.01, 0.005)
    )
    for name in ("residual_point_mass", "residual_mujoco"):
        ratio = np.abs(getattr(coarse, name)).max() / np.abs(getattr(fine, name)).max()
        assert abs(np.log2(ratio) - order) < 0.15, f"{integrator} {name}: ratio {ratio}"


def test_euler_fails_the_balance(example3a, book_arm, model_path) -> None:
    """First order: 4e-2 J at 1 ms, eight orders over the bound."""
    b = _balance(example3a, book_arm, model_path, 0.001, "euler")
    found = energy.checks_of(b)
    assert [c.passed for c in found] == [False, False]
    assert all(c.value > 1e-2 for c in found)
    assert "first-order integrator" in found[0].detail


@pytest.mark.slow
def test_wrong_g_fails_only_the_point_mass_balance(mutant_results) -> None:
    """MuJoCo's balance holds on its own model; the book's energy (g = 9.8) does not."""
    results = mutant_results(('gravity="0 -9.8 0"', 'gravity="0 -9.81 0"'))
    mj, pm = (find(results.checks, n) for n in NAMES)
    assert mj.passed and not pm.passed
    # 0.01 m/s^2 times the masses' rise: m1 dy1 + m2 * 1.0 m.
    assert 0.04 < pm.value < 0.07, pm.value
    assert "MuJoCo's own balance holds" in pm.detail


@pytest.mark.slow
def test_damping_fails_both_balances(mutant_results) -> None:
    results = mutant_results(('damping="0"', 'damping="0.05"'))
    assert [find(results.checks, n).passed for n in NAMES] == [False, False]


def test_energy_json(example3a_results) -> None:
    doc = example3a_results.to_dict()["energy"]
    series = doc["series"]
    assert set(series) == {
        "decimation", "t", "work", "kinetic", "potential", "mujoco_kinetic",
        "mujoco_potential", "residual_point_mass", "residual_mujoco",
    }  # fmt: skip
    # 1001 rows are under arrays.MAX_ROWS: every one is kept.
    assert series.pop("decimation") == {
        "every": 1, "rows": 1001, "of": 1001, "max_rows": MAX_ROWS, "index": list(range(1001))
    }  # fmt: skip
    assert all(len(v) == 1001 for v in series.values())
    assert series["work"][0] == 0.0
    assert doc["max_residual_mujoco_j"] == max(abs(x) for x in series["residual_mujoco"])


def _float32_balance(residual_j: float, *, steps: int = 6400, work_j: float = 14.7):  # type: ignore[no-untyped-def]
    """A balance whose residual peaks at `residual_j`, with its refinement as MuJoCo Warp
    makes it (runs.horizontal at 0.25 ms: 4.2e-5 J at dt, dt/2 and dt/4 alike)."""
    from validate.checks import tolerances_float32
    from validate.checks.verification import Refinement

    t = np.linspace(0.0, 1.6, steps + 1)
    w = work_j * np.sin(0.5 * np.pi * t / 1.6)
    residual = residual_j * np.sin(np.pi * t / 1.6)
    # The energy stage's float32 floor: sqrt(4 N) u max|W| of the finest rerun.
    floor = tolerances_float32.float32_state_floor(work_j, 4 * steps)
    refined = Refinement(
        quantity="energy residual", unit="J", dts=(0.00025, 0.000125, 0.0000625),
        errors=(residual_j, 1.01 * residual_j, 0.99 * residual_j), expected_order=4,
        observed_order=float("nan") if 0.02 * residual_j <= floor else 0.0,
        extrapolated=0.97 * residual_j, floor=floor,
        differences=(0.01 * residual_j, 0.02 * residual_j),
    )  # fmt: skip
    return energy.EnergyBalance(
        t=t, work=w, kinetic=w + residual, potential=0 * t, mujoco_kinetic=w + residual,
        mujoco_potential=0 * t, refinements=(refined, refined),
    )  # fmt: skip


def test_float32_balance_takes_float32s_floor_and_says_so() -> None:
    """Warp's 4.2e-5 J on runs.horizontal (sqrt(N) u max|W| = 7e-5 J at N = 6400): at
    float32's floor, within 10 sqrt(N) u max|W| + 1e-6 max|W|; float64's bound fails it."""
    from validate.checks import tolerances_float32

    b = _float32_balance(4.22e-5)
    bound = 1e-6 * 14.7 + 10 * np.sqrt(6400) * 2.0**-24 * 14.7
    tol = tolerances_float32.float32_energy_tolerance(14.7, 6400)
    assert tol.value == pytest.approx(bound, rel=1e-12) and "float32" in tol.reason
    for name in NAMES:
        c = find(energy.checks_of(b, float32=True), name)
        assert c.passed and c.tolerance == pytest.approx(bound, rel=1e-12), c.detail
        assert "within float32's round-off floor (MuJoCo Warp's state is float32)" in c.detail
        assert "integrator's (it vanishes" not in c.detail
        # MuJoCo C's float64 bound on the same numbers fails; never "the integrator's".
        c64 = find(energy.checks_of(b), name)
        assert not c64.passed and "the integrator's (it vanishes" not in c64.detail


def test_float32_balance_well_above_its_floor_fails() -> None:
    """Ten times the float32 bound, not shrinking with dt: physics, not round-off."""
    from validate.checks import tolerances_float32

    bound = tolerances_float32.float32_energy_tolerance(14.7, 6400).value
    for name in NAMES:
        c = find(energy.checks_of(_float32_balance(10 * bound), float32=True), name)
        assert not c.passed and c.value == pytest.approx(10 * bound)
        assert "round-off floor" not in c.detail and "integrator's" not in c.detail


def test_a_coarse_run_above_the_floor_is_not_called_at_it() -> None:
    # The run at dt above round-off, its two reruns at it: the residual is the integrator's
    # (dt/2 meets the tolerance), not round-off's, on float64 as on Warp.
    from validate.checks.verification import Refinement

    b = _float32_balance(4.22e-5)
    # verification.refine gives no order (NaN) when one pair of runs is within the floor.
    coarse = Refinement("energy residual", "J", (1e-3, 5e-4, 2.5e-4), (1e-3, 1e-12, 1e-12),
                        4, float("nan"), 0.0, 1e-10, (1e-3, 0.0))  # fmt: skip
    b = dataclasses.replace(b, refinements=(coarse, coarse))
    for float32 in (False, True):
        c = find(energy.checks_of(b, float32=float32), CheckId.ENERGY_MUJOCO)
        assert "round-off" not in c.detail and "float32's" not in c.detail, c.detail
