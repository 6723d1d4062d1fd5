"""Items 2 and 3: joint torques of many random states, three libraries, several batchings.

Item 2 sets the vectorised closed form, `closed_form.torques` ((3.14), (3.21)), against one
`pin.rnea` call per state from Python. Item 3 sets each engine's best batching from
Python against its plain loop:

* Pinocchio 4: `pinocchio.rneaInParallel` over a `ModelPool`, on 1 and on all threads;
* MuJoCo 4: nothing batches `mj_inverse` (`mujoco.rollout` and `mujoco.batch` step and
  run forward stages only), so: Python threads with one MjData each (the bindings
  release the GIL inside `mj_inverse`), and `mujoco.batch`'s threaded forward stages,
  from which tau = M qacc + qfrc_bias - qfrc_passive, what `mj_inverse` computes on a
  model without constraints.

States are drawn uniformly: theta in [-pi, pi] rad, omega in [-5, 5] rad/s, alpha in
[-10, 10] rad/s^2 (well inside the 300 rad/s^2 up to which TORQUE_ATOL holds the pseudo-inertias).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import mujoco
import numpy as np
import pinocchio as pin
from bench_common import Record, consistency, figure, interleaved, rate, ratio, target
from mujoco import batch as mj_batch

from validate.arm import closed_form
from validate.checks import tolerances
from validate.checks.torques import torque_scale
from validate.engines import mujoco_arm, mujoco_model, pinocchio_model
from validate.task import scenario

TARGET_STATES_PER_S = 1e7
# States per call of the blocked closed form: its ~40 temporaries stay in L2 (64 KiB each).
BLOCK = 8192
# mujoco.batch's M, qfrc_bias and qfrc_passive are the fields mj_inverse combines; only
# the order of the products in M qacc could differ, by an ulp of torques under 1e3 N*m.
MJ_BATCH_ATOL = 1e-12


def random_states(n: int, *, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta [rad], omega [rad/s], alpha [rad/s^2], each shape (n, 2)."""
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (n, 2)),
        rng.uniform(-5.0, 5.0, (n, 2)),
        rng.uniform(-10.0, 10.0, (n, 2)),
    )


def _models() -> tuple[mujoco.MjModel, pin.Model, closed_form.Arm]:
    path = scenario.default_model_path()
    model = mujoco_arm.load(path)
    facts = mujoco_arm.facts(model)
    return model, pinocchio_model.from_mujoco(model), facts.arm


def torques(*, n: int, rounds: int) -> Record:
    """Item 2: states per second of the closed form and of a pin.rnea loop."""
    _, pin_model, arm = _models()
    theta, omega, alpha = random_states(n, seed=2)

    def blocks() -> np.ndarray:
        out = np.empty((n, 2))
        for s in range(0, n, BLOCK):
            e = min(s + BLOCK, n)
            out[s:e] = closed_form.torques(theta[s:e], omega[s:e], alpha[s:e], arm).total
        return out

    def trig() -> None:
        # The four sines and cosines closed_form.torques takes: a floor for any numpy form.
        theta1, theta2 = theta[:, 0], theta[:, 1]
        np.sin(theta2), np.cos(theta2), np.cos(theta1), np.cos(theta1 + theta2)

    samples = interleaved(
        {
            "analytic": lambda: closed_form.torques(theta, omega, alpha, arm).total,
            "analytic_blocks": blocks,
            "trig": trig,
            "rnea_loop": lambda: pinocchio_model.rnea(pin_model, theta, omega, alpha),
        },
        rounds=rounds,
    )
    rates = {name: rate(s, n) for name, s in samples.items()}
    one_call = closed_form.torques(theta, omega, alpha, arm).total
    rnea = pinocchio_model.rnea(pin_model, theta, omega, alpha)
    torque_tol = tolerances.torque_tolerance(torque_scale(one_call, rnea))
    best = rates["analytic"]["value"]
    return {
        "title": "vectorised analytic torques vs one pin.rnea call per state",
        "size": {"states": n, "rounds": rounds, "block": BLOCK},
        "figures": {
            "analytic_one_call": rates["analytic"],
            "analytic_in_blocks": rates["analytic_blocks"],
            "pin_rnea_python_loop": rates["rnea_loop"],
            "trig_floor_one_call": rates["trig"],
            "analytic_one_call_time": figure(samples["analytic"], unit="ns/state", scale=1e9 / n),
            "pin_rnea_python_loop_time": figure(
                samples["rnea_loop"], unit="ns/state", scale=1e9 / n
            ),
        },
        "ratios": {
            "analytic_over_rnea_loop": ratio(
                best, rates["rnea_loop"]["value"], "analytic_one_call / pin_rnea_python_loop"
            ),
            "trig_share_of_one_call": ratio(
                best, rates["trig"]["value"], "analytic_one_call / trig_floor_one_call (time share)"
            ),
            "blocks_over_one_call": ratio(
                rates["analytic_blocks"]["value"], best, "analytic_in_blocks / analytic_one_call"
            ),
        },
        "targets": [
            target("analytic_one_call [states/s]", best, TARGET_STATES_PER_S, sense=">="),
            target(
                "analytic_in_blocks [states/s]",
                rates["analytic_blocks"]["value"],
                TARGET_STATES_PER_S,
                sense=">=",
            ),
        ],
        "consistency": [
            consistency(
                "analytic vs pin.rnea",
                float(np.abs(one_call - rnea).max()),
                torque_tol.value,
                unit="N*m",
                reason=torque_tol.reason,
            ),
            consistency(
                "analytic in blocks vs one call",
                float(np.abs(blocks() - one_call).max()),
                0.0,
                unit="N*m",
                reason="the same elementwise arithmetic on the same states",
            ),
        ],
    }


def _rnea_pool(model: pin.Model, threads: int, theta, omega, alpha) -> np.ndarray:
    # rneaInParallel takes one state per column.
    pool = pin.ModelPool(model, threads)
    return pin.rneaInParallel(threads, pool, theta.T, omega.T, alpha.T).T


def _inverse_rows(model: mujoco.MjModel, theta, omega, alpha, out: np.ndarray, rows) -> None:
    """mj_inverse for the given rows, in an MjData of its own, views taken once."""
    data = mujoco.MjData(model)
    qpos, qvel, qacc, qfrc = data.qpos, data.qvel, data.qacc, data.qfrc_inverse
    for k in rows:
        qpos[:] = theta[k]
        qvel[:] = omega[k]
        qacc[:] = alpha[k]
        mujoco.mj_inverse(model, data)
        out[k] = qfrc


def _inverse_threads(model: mujoco.MjModel, threads: int, theta, omega, alpha) -> np.ndarray:
    out = np.empty_like(theta)
    n = len(theta)
    with ThreadPoolExecutor(threads) as ex:
        parts = [range(i * n // threads, (i + 1) * n // threads) for i in range(threads)]
        for f in [ex.submit(_inverse_rows, model, theta, omega, alpha, out, p) for p in parts]:
            f.result()
    return out


def _inverse_batch(model: mujoco.MjModel, threads: int, theta, omega, alpha) -> np.ndarray:
    """tau = M qacc + qfrc_bias - qfrc_passive from mujoco.batch's threaded forward stages."""
    b = mj_batch.Batch(model, len(theta), threads)
    # Outputs must be bound before the call that computes them.
    values, bias, passive = b.bind("M"), b.bind("qfrc_bias"), b.bind("qfrc_passive")
    b.qpos[:] = theta
    b.qvel[:] = omega
    b.forward(stage=mujoco.mjtStage.mjSTAGE_VEL)
    # M is stored as the CSR lower triangle; fill both triangles of a dense copy.
    rows = np.repeat(np.arange(model.nv), model.M_rownnz)
    cols = model.M_colind
    M = np.zeros((len(theta), model.nv, model.nv))
    M[:, rows, cols] = values
    M[:, cols, rows] = values
    return np.einsum("nij,nj->ni", M, alpha) + bias - passive


def cross_check(*, n: int, rounds: int) -> Record:
    """Item 3: each engine's best batching from Python against its plain loop."""
    model, pin_model, _ = _models()
    theta, omega, alpha = random_states(n, seed=3)
    threads = os.cpu_count() or 1
    all_rows = range(n)

    def hoisted() -> np.ndarray:
        out = np.empty_like(theta)
        _inverse_rows(model, theta, omega, alpha, out, all_rows)
        return out

    variants = {
        "rnea_loop": lambda: pinocchio_model.rnea(pin_model, theta, omega, alpha),
        "rnea_pool_1": lambda: _rnea_pool(pin_model, 1, theta, omega, alpha),
        "rnea_pool_all": lambda: _rnea_pool(pin_model, threads, theta, omega, alpha),
        "inverse_loop": lambda: mujoco_model.inverse(model, theta, omega, alpha).tau,
        "inverse_loop_views_once": hoisted,
        "inverse_threads": lambda: _inverse_threads(model, threads, theta, omega, alpha),
        "batch_forward": lambda: _inverse_batch(model, threads, theta, omega, alpha),
    }
    samples = interleaved(variants, rounds=rounds)
    rates = {name: rate(s, n) for name, s in samples.items()}
    results = {name: f() for name, f in variants.items()}
    v = {name: r["value"] for name, r in rates.items()}
    best_pin = max(("rnea_pool_1", "rnea_pool_all"), key=v.__getitem__)
    best_mj = max(
        ("inverse_loop_views_once", "inverse_threads", "batch_forward"), key=v.__getitem__
    )

    def same(what: str, a: str, b: str, tolerance: float, reason: str) -> Record:
        gap = float(np.abs(results[a] - results[b]).max())
        return consistency(what, gap, tolerance, unit="N*m", reason=reason)

    torque_tol = tolerances.torque_tolerance(torque_scale(results["rnea_loop"]))
    rnea_twice = "the same RNEA of the same model on the same states"
    inverse_twice = "the same mj_inverse calls, one MjData per thread"
    agreement = [
        same("rneaInParallel, 1 thread vs loop", "rnea_pool_1", "rnea_loop", 0.0, rnea_twice),
        same("rneaInParallel, all threads vs loop", "rnea_pool_all", "rnea_loop", 0.0, rnea_twice),
        same("mj_inverse, views once vs loop", "inverse_loop_views_once", "inverse_loop", 0.0,
             inverse_twice),
        same("mj_inverse, threads vs loop", "inverse_threads", "inverse_loop", 0.0, inverse_twice),
        same("mujoco.batch M qacc + bias - passive vs mj_inverse", "batch_forward",
             "inverse_loop", MJ_BATCH_ATOL, "the fields mj_inverse combines, in another order"),
        same("RNEA vs mj_inverse", "rnea_loop", "inverse_loop", torque_tol.value,
             torque_tol.reason),
    ]  # fmt: skip
    return {
        "title": "RNEA and mj_inverse: best batching from Python vs a plain loop",
        "size": {"states": n, "rounds": rounds, "threads": threads},
        "figures": {
            "pin_rnea_loop": rates["rnea_loop"],
            "pin_rneaInParallel_1_thread": rates["rnea_pool_1"],
            "pin_rneaInParallel_all_threads": rates["rnea_pool_all"],
            "mj_inverse_loop": rates["inverse_loop"],
            "mj_inverse_loop_views_once": rates["inverse_loop_views_once"],
            "mj_inverse_python_threads": rates["inverse_threads"],
            "mujoco_batch_forward_all_threads": rates["batch_forward"],
        },
        "ratios": {
            "pin_speedup": ratio(v[best_pin], v["rnea_loop"], f"{best_pin} / rnea_loop"),
            "pin_thread_scaling": ratio(
                v["rnea_pool_all"], v["rnea_pool_1"], "rnea_pool_all / rnea_pool_1"
            ),
            "mujoco_speedup": ratio(v[best_mj], v["inverse_loop"], f"{best_mj} / inverse_loop"),
            "mj_python_threads_speedup": ratio(
                v["inverse_threads"],
                v["inverse_loop_views_once"],
                "inverse_threads / inverse_loop_views_once",
            ),
        },
        "targets": [],
        "consistency": agreement,
        "notes": [
            f"best Pinocchio batching: {best_pin}; best MuJoCo path: {best_mj}",
            "mujoco.batch has no inverse dynamics; its forward stages give M and qfrc_bias, "
            "which equal mj_inverse's result only without constraints (this arm has none)",
        ],
    }
