"""MuJoCo adapter: open-loop runs of the arm, held controls or stage torques.

`simulate` and `simulate_batch` drive MuJoCo through `mujoco.rollout` over precomputed
controls, each row held over its step; `simulate_stage_torques` sets the torque of each
RK4 stage through `mjcb_control` (the harness's own RK4 over `mj_forward` is
:mod:`validate.engines.reference_rk4`). End-effector positions are always recomputed
from the recorded `qpos`.

A run can diverge: MuJoCo then warns (mjWARN_BADQACC and friends), resets the state to
the model's reference at t = 0, and `mujoco.rollout` stops and repeats the last state.
Every :class:`~validate.engines.runs.Rollout` finds where its run stopped being the run's
(its `divergence`) and holds NaN from there on.
"""

from __future__ import annotations

import contextlib
import copy
import math
from collections.abc import Callable, Iterator, Sequence
from typing import TypedDict

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from validate.arrays import FloatArray
from validate.engines.mujoco_arm import SITE_NAME
from validate.engines.mujoco_model import warning_texts, warnings
from validate.engines.runs import RESET_WARNINGS, Divergence, Rollout, why

INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
_STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def simulate(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrl: FloatArray,
    *,
    dt: float,
    integrator: str,
    site: str = SITE_NAME,
    axes: int = 2,
) -> Rollout:
    """Runs MuJoCo open loop with `mujoco.rollout` over precomputed controls.

    Each control row is held over its whole step (MuJoCo's RK4 included: `ctrl` does not
    change between stages).

    Args:
        model: The compiled arm; its timestep and integrator are set on a copy.
        qpos0: Initial joint angles [rad], shape (2,).
        qvel0: Initial joint rates [rad/s], shape (2,).
        ctrl: Motor controls [N*m], shape (n, 2); row k acts on step k.
        dt: Timestep in [s].
        integrator: One of "euler", "implicitfast", "rk4".
        site: The site whose position the rollout records (the book's end effector).
        axes: How many of its coordinates: 2, (x, y) in the book's plane; 3 for a robot.
    """
    if ctrl.ndim != 2 or ctrl.shape[1] != model.nu:
        raise ValueError(f"ctrl must have shape (n, {model.nu}), got {ctrl.shape}")
    run_model = _run_model(model, dt=dt, integrator=integrator)
    data = mujoco.MjData(run_model)
    initial = _initial_state(run_model, qpos0, qvel0, data=data)
    with control_callback(None), warning_texts() as texts:
        state, _ = mj_rollout.rollout(run_model, data, initial[None], ctrl[None])
    t, qpos, qvel = _split_state(run_model, np.concatenate([initial[None], state[0]]))
    run_warnings = warnings(data, texts)
    # After an RK4 step, site_xpos belongs to the last stage, not to the new state:
    # measure from the recorded qpos. The run's MjData is reused (a new one costs ~0.5 ms).
    positions = site_positions(run_model, qpos, data=data, site=site, axes=axes)
    return Rollout(t=t, qpos=qpos, qvel=qvel, site=positions, warnings=run_warnings)


def site_positions(
    model: mujoco.MjModel,
    qpos: FloatArray,
    *,
    data: mujoco.MjData | None = None,
    site: str = SITE_NAME,
    axes: int = 2,
) -> FloatArray:
    """A site's position in [m] by MuJoCo's forward kinematics, shape (n, axes): the
    book's end effector (x, y) by default.

    Args:
        model: The compiled arm.
        qpos: Joint angles [rad], shape (n, 2).
        data: MjData of `model` to compute in (its qpos and kinematics are overwritten);
            a new one when None.
        site: The site's name. axes: Its first `axes` coordinates.
    """
    found = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    data = mujoco.MjData(model) if data is None else data
    # Views taken once: every MjData attribute access builds a new array, which made up
    # half the cost of this loop.
    qpos_now, site_xpos = data.qpos, data.site_xpos
    out = np.empty((len(qpos), axes))
    for k in range(len(qpos)):
        qpos_now[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        out[k] = site_xpos[found, :axes]
    return out


def simulate_batch(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrl: FloatArray,
    *,
    dt: float,
    integrators: Sequence[str],
    nthread: int = 2,
) -> tuple[Rollout, ...]:
    """Several held-control runs of one length in one `mujoco.rollout` call.

    `rollout` takes a sequence of models with the same size signature, so the runs may
    differ in integrator; each is a copy of `model` with `dt` and its integrator set.
    As in :func:`simulate`, each control row is held over its whole step.

    Args:
        model: The compiled arm.
        qpos0: Initial joint angles [rad], shape (2,).
        qvel0: Initial joint rates [rad/s], shape (2,).
        ctrl: Motor controls [N*m], shape (b, n, 2); ctrl[i, k] acts on step k of run i.
        dt: Timestep in [s], shared by the runs.
        integrators: One of "euler", "implicitfast", "rk4" per run, length b.
        nthread: Threads of the rollout (one MjData each).

    Returns:
        One Rollout per run, with the warnings of that run alone. MuJoCo counts warnings
        per MjData, and the rollout's threads share theirs among the runs in whatever
        order they pick them up, so a batch's warnings cannot be told apart: when any run
        warned, every run is made again on its own (:func:`simulate`, one MjData each),
        which computes the same states, and each keeps its own warnings.
    """
    if ctrl.ndim != 3 or ctrl.shape[0] != len(integrators) or ctrl.shape[2] != model.nu:
        raise ValueError(
            f"ctrl must have shape ({len(integrators)}, n, {model.nu}), got {ctrl.shape}"
        )
    models = [_run_model(model, dt=dt, integrator=name) for name in integrators]
    datas = [mujoco.MjData(models[0]) for _ in range(max(1, min(nthread, len(models))))]
    initial = _initial_state(models[0], qpos0, qvel0, data=datas[0])
    with control_callback(None), warning_texts() as texts:
        state, _ = mj_rollout.rollout(models, datas, np.tile(initial, (len(models), 1)), ctrl)
    if texts or any(warnings(d) for d in datas):
        return tuple(
            simulate(model, qpos0, qvel0, run_ctrl, dt=dt, integrator=name)
            for run_ctrl, name in zip(ctrl, integrators, strict=True)
        )
    runs = []
    for run_model, run_state in zip(models, state, strict=True):
        states = np.concatenate([initial[None], run_state])
        t, qpos, qvel = _split_state(run_model, states)
        site = site_positions(run_model, qpos, data=datas[0])
        runs.append(Rollout(t=t, qpos=qpos, qvel=qvel, site=site, warnings=()))
    return tuple(runs)


def simulate_stage_torques(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    tau_start: FloatArray,
    tau_mid: FloatArray,
    tau_end: FloatArray,
    *,
    dt: float,
) -> Rollout:
    """MuJoCo's RK4 with the torque of each stage's own time, set by `mjcb_control`.

    MuJoCo calls the control callback at the four RK4 stages of a step [t, t + dt] with
    `d.time` = t, t + dt/2, t + dt/2, t + dt. The callback is told the current step, so
    a stage at t + dt takes the step's own (left-sided) torque even where t + dt is a
    switch time that the next step's first stage sees from the right.

    A diverging run is reset by MuJoCo inside `mj_step`, which then calls the callback
    at `d.time` = 0 (or its RK4 stages from 0): a time outside the step. The callback
    never raises (an exception inside MuJoCo's call would leave the step half done); it
    records the reset and holds no torque, and the run stops after that step, its
    remaining rows NaN (see :class:`Rollout`). The callback is cleared afterwards, also
    on error: it would stay installed, inside `rollout` too.

    Args:
        model: The compiled arm; a copy runs with RK4 and `dt`.
        qpos0, qvel0: Initial state [rad], [rad/s], shape (2,).
        tau_start: Torque at each step's start t_k, right-sided [N*m], shape (n, 2).
        tau_mid: Torque at t_k + dt/2 [N*m], shape (n, 2).
        tau_end: Torque at t_k + dt, left-sided [N*m], shape (n, 2).
        dt: Timestep in [s].
    """
    n = len(tau_start)
    if not (tau_start.shape == tau_mid.shape == tau_end.shape == (n, model.nu)):
        raise ValueError(
            f"stage torques must share shape (n, {model.nu}); got {tau_start.shape}, "
            f"{tau_mid.shape}, {tau_end.shape}"
        )
    run_model = _run_model(model, dt=dt, integrator="rk4")
    data = mujoco.MjData(run_model)
    data.qpos[:] = qpos0
    data.qvel[:] = qvel0
    stages = (tau_start, tau_mid, tau_end)
    k, t_k = 0, 0.0  # the current step and its start time, read by the callback
    outside: list[float] = []  # times the callback was called at outside the step

    def control(_m: mujoco.MjModel, d: mujoco.MjData) -> None:
        # 0, 1 or 2 half steps into the current step; anything else is a reset's call.
        half_steps = round((d.time - t_k) / (0.5 * dt)) if math.isfinite(d.time) else -1
        if half_steps in (0, 1, 2):
            d.ctrl[:] = stages[half_steps][k]
        else:
            outside.append(float(d.time))
            d.ctrl[:] = 0.0

    qpos = np.full((n + 1, run_model.nq), np.nan)
    qvel = np.full((n + 1, run_model.nv), np.nan)
    t = np.full(n + 1, np.nan)
    qpos[0], qvel[0], t[0] = data.qpos, data.qvel, data.time
    resets = [int(getattr(mujoco.mjtWarning, name)) for name in RESET_WARNINGS]
    numbers = data.warning.number  # a live view of MuJoCo's warning counts
    diverged = None
    with control_callback(control), warning_texts() as texts:
        for k in range(n):  # the callback reads k and t_k
            t_k = data.time
            mujoco.mj_step(run_model, data)
            # After a reset MuJoCo calls the callback at t = 0 or its RK4 stages from 0:
            # outside any step but the first, where only the warning tells.
            if outside or (k == 0 and numbers.any() and numbers[resets].any()):
                # Row k + 1 is not the run's state: it and the rows after stay NaN.
                how = "MuJoCo reset the state"
                if outside:
                    how += f" (it called mjcb_control at t = {outside[0]:.6g} s, outside the step)"
                diverged = Divergence(k + 1, float(t_k), how, why(warnings(data, texts)))
                break
            qpos[k + 1], qvel[k + 1], t[k + 1] = data.qpos, data.qvel, data.time
    site = site_positions(run_model, qpos)
    run_warnings = warnings(data, texts)
    return Rollout(t=t, qpos=qpos, qvel=qvel, site=site, warnings=run_warnings, divergence=diverged)


@contextlib.contextmanager
def control_callback(
    callback: Callable[[mujoco.MjModel, mujoco.MjData], None] | None,
) -> Iterator[None]:
    """Installs `callback` as MuJoCo's global `mjcb_control` while the block runs.

    The callback stays installed until replaced, also inside `rollout`, so the one that
    was there before (None, or a caller's own) is put back afterwards, also on error; a
    held-control run installs None, so no caller's callback overrides its controls.
    """
    previous = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(callback)
    try:
        yield
    finally:
        mujoco.set_mjcb_control(previous)


class ModelOptions(TypedDict):
    """The model file's own integrator and timestep [s], by the settings' keys."""

    model_integrator: str
    model_timestep: float


def model_options(model: mujoco.MjModel) -> ModelOptions:
    """The integrator and timestep [s] the model file itself sets (its `<option>`), which
    every run replaces by its own (:func:`_run_model`), under the keys of the settings:
    `model_integrator` ("euler", "rk4", "implicit", "implicitfast") and `model_timestep`."""
    name = mujoco.mjtIntegrator(model.opt.integrator).name
    return {
        "model_integrator": name.removeprefix("mjINT_").lower(),
        "model_timestep": float(model.opt.timestep),
    }


def _run_model(model: mujoco.MjModel, *, dt: float, integrator: str) -> mujoco.MjModel:
    """`model` with timestep `dt` and `integrator`: itself if it has them, else a copy.

    A copy costs ~0.4 ms; the shipped model already has Example 3A's dt and RK4. Callers
    must not modify the result, which may be the caller's own model.
    """
    if model.opt.timestep == dt and model.opt.integrator == INTEGRATORS[integrator]:
        return model
    run_model = copy.copy(model)
    run_model.opt.timestep = dt
    run_model.opt.integrator = INTEGRATORS[integrator]
    return run_model


def _initial_state(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    *,
    data: mujoco.MjData | None = None,
) -> FloatArray:
    """The `_STATE_SPEC` state at qpos0, qvel0, set in `data` (a new MjData when None)."""
    data = mujoco.MjData(model) if data is None else data
    data.qpos[:] = qpos0
    data.qvel[:] = qvel0
    initial = np.empty(mujoco.mj_stateSize(model, _STATE_SPEC))
    mujoco.mj_getState(model, data, initial, _STATE_SPEC)
    return initial


def _split_state(model: mujoco.MjModel, states: FloatArray) -> tuple[FloatArray, ...]:
    """(t, qpos, qvel) from rows of `_STATE_SPEC` states."""
    nq, nv = model.nq, model.nv
    return states[:, 0], states[:, 1 : 1 + nq], states[:, 1 + nq : 1 + nq + nv]
