"""The harness's own integrator: classical RK4 over MuJoCo's `mj_forward` accelerations,
with the exact torque of each stage's time.

MuJoCo's RK4 holds ctrl over a step (or takes it from `mjcb_control`); this one is
written out here, so that the convergence study has a fourth-order run whose every line
a reader can check: `ForwardDynamics` is `mj_forward` as the right-hand side,
`reference_rk4` the integrator, `reference_rollout` its run as a Rollout.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines.mujoco_model import warning_texts, warnings
from validate.engines.mujoco_sim import control_callback, site_positions
from validate.engines.runs import MAX_STATE_VALUE, Rollout


class ForwardDynamics:
    """qacc = f(q, qd, tau) by `mj_forward`: the right-hand side of a harness integrator.

    Each call sets qpos, qvel and ctrl on a private MjData and runs `mj_forward`; the
    result is MuJoCo's joint acceleration, constraints and passive forces included.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self._model = model
        self._data = mujoco.MjData(model)
        # Views of the data's arrays, taken once: each call is on the harness's hot path.
        self._qpos, self._qvel = self._data.qpos, self._data.qvel
        self._ctrl, self._qacc = self._data.ctrl, self._data.qacc

    def __call__(self, q: FloatArray, qd: FloatArray, tau: FloatArray) -> FloatArray:
        """Joint acceleration [rad/s^2], shape (2,), at q [rad], qd [rad/s], tau [N*m]."""
        self._qpos[:] = q
        self._qvel[:] = qd
        self._ctrl[:] = tau
        mujoco.mj_forward(self._model, self._data)
        return self._qacc.copy()

    def warnings(self, texts: Sequence[str] = ()) -> tuple[str, ...]:
        """MuJoCo warnings counted over all calls so far, then each distinct text of `texts`."""
        return warnings(self._data, texts)


def reference_rk4(
    forward: ForwardDynamics,
    q0: FloatArray,
    qd0: FloatArray,
    tau_start: FloatArray,
    tau_mid: FloatArray,
    tau_end: FloatArray,
    *,
    dt: float,
) -> FloatArray:
    """Classical RK4 on y = (q, qd), y' = (qd, f(q, qd, tau(t))), with exact stage torques.

    Args:
        forward: The acceleration f [rad/s^2] (MuJoCo's `mj_forward`).
        q0, qd0: Initial state [rad], [rad/s], shape (2,).
        tau_start, tau_mid, tau_end: Stage torques [N*m], shape (N, 2), as from
            :func:`validate.task.plan.stage_torques`.
        dt: Timestep [s].

    Returns:
        Joint angles at the step times [rad], shape (N + 1, 2); NaN from the first state
        that is NaN, infinite or above mjMAXVAL on (`mj_forward` does not check or reset).
    """
    return _reference_states(forward, q0, qd0, tau_start, tau_mid, tau_end, dt=dt)[0]


def reference_rollout(
    model: mujoco.MjModel,
    q0: FloatArray,
    qd0: FloatArray,
    tau_start: FloatArray,
    tau_mid: FloatArray,
    tau_end: FloatArray,
    *,
    dt: float,
) -> Rollout:
    """:func:`reference_rk4` over `model`'s `mj_forward` (args as there, the compiled arm for
    its ForwardDynamics), as a Rollout at t = k dt with the warnings of every `mj_forward`
    of it: counts and texts, none printed or logged."""
    forward = ForwardDynamics(model)
    with warning_texts() as texts:  # else MuJoCo prints them and appends to MUJOCO_LOG.TXT
        qpos, qvel = _reference_states(forward, q0, qd0, tau_start, tau_mid, tau_end, dt=dt)
    t = dt * np.arange(len(qpos), dtype=float)
    site = site_positions(model, qpos)
    return Rollout(t=t, qpos=qpos, qvel=qvel, site=site, warnings=forward.warnings(texts))


def _reference_states(
    forward: ForwardDynamics,
    q0: FloatArray,
    qd0: FloatArray,
    tau_start: FloatArray,
    tau_mid: FloatArray,
    tau_end: FloatArray,
    *,
    dt: float,
) -> tuple[FloatArray, FloatArray]:
    """(qpos, qvel) of :func:`reference_rk4`, shape (N + 1, 2) each."""
    h = dt
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    out = np.empty((len(tau_start) + 1, len(q)))
    out_qd = np.empty((len(tau_start) + 1, len(qd)))
    out[0], out_qd[0] = q, qd
    # A diverging run's inf and NaN are cut off below; no caller's mjcb_control sets ctrl.
    with np.errstate(over="ignore", invalid="ignore"), control_callback(None):
        for k in range(len(tau_start)):
            a1 = forward(q, qd, tau_start[k])
            v2 = qd + 0.5 * h * a1
            a2 = forward(q + 0.5 * h * qd, v2, tau_mid[k])
            v3 = qd + 0.5 * h * a2
            a3 = forward(q + 0.5 * h * v2, v3, tau_mid[k])
            v4 = qd + h * a3
            a4 = forward(q + h * v3, v4, tau_end[k])
            q = q + (h / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4)
            qd = qd + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            out[k + 1], out_qd[k + 1] = q, qd
        # From the first state beyond MuJoCo's own bound of a usable one (where its mj_step
        # would reset) the run is not the run: NaN. Judged once, after the loop (per step
        # it cost 7 us of the 40).
        usable = (np.abs(np.concatenate([out, out_qd], axis=1)) <= MAX_STATE_VALUE).all(axis=1)
    if not usable.all():
        first = int(np.argmin(usable))
        out[first:], out_qd[first:] = np.nan, np.nan
    return out, out_qd
