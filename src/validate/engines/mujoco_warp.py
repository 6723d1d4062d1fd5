"""MuJoCo Warp adapter: the same arm on MuJoCo's GPU engine, in float32.

The only module that imports `warp` and `mujoco_warp` (the optional `warp` extra). The
compiled MjModel is handed to `mjw.put_model` as it is, so Warp runs the very MJCF that
MuJoCo C runs. Warp computes in float32 (unit round-off 2^-24): its states and controls
are rounded to float32 on the way in and read back as float64.

`simulate` steps Warp's RK4 with each control row held over its step, as
:func:`validate.engines.mujoco_sim.simulate` does, and returns the same Rollout record;
the end-effector site is recomputed from the recorded qpos by MuJoCo C's forward
kinematics (float64), so the position error is the state's, not the kinematics'.
`inverse` runs `mjw.inverse` over many states in one launch, one state per world.

Runs on a CUDA device when Warp finds one, else on Warp's CPU device; `info` says which.
The first call compiles Warp's kernels (about 20 s on this project's machines), which
Warp caches on disk (its kernel cache) for later processes.
"""

from __future__ import annotations

import contextlib
import copy
import importlib.metadata
import io
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines.mujoco_sim import site_positions
from validate.engines.runs import Rollout
from validate.errors import ValidateError

INSTALL = "pip install '.[warp]'"
PRECISION = "float32"
# Unit round-off of float32, the precision every Warp array of the arm is kept in.
UNIT_ROUNDOFF = 2.0**-24
_INTEGRATORS = ("euler", "implicitfast", "rk4")


def available() -> bool:
    """Whether the `warp` extra (mujoco-warp and warp-lang) is installed."""
    try:
        importlib.metadata.version("mujoco-warp")
        importlib.metadata.version("warp-lang")
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def require() -> None:
    """Refuses `--engine warp` without the extra, with the command that installs it.

    Raises:
        ValidateError: one line naming the install command.
    """
    if not available():
        raise ValidateError(
            f"--engine warp needs MuJoCo Warp, which is not installed: run {INSTALL}"
        )


@dataclass(frozen=True)
class EngineInfo:
    """Which engine ran, for the JSON and the page.

    Attributes:
        engine: "mujoco" (MuJoCo C) or "warp" (MuJoCo Warp).
        version: The engine's package version (mujoco, or mujoco-warp with warp-lang's).
        precision: "float64" or "float32".
        device: "cpu" for MuJoCo C; Warp's device, e.g. "cpu" or "cuda:0".
    """

    engine: str
    version: str
    precision: str
    device: str

    def to_dict(self) -> dict[str, str]:
        return {
            "engine": self.engine,
            "version": self.version,
            "precision": self.precision,
            "device": self.device,
        }


def mujoco_c_info() -> EngineInfo:
    """MuJoCo C's record: float64 on the CPU."""
    return EngineInfo("mujoco", mujoco.__version__, "float64", "cpu")


def info() -> EngineInfo:
    """MuJoCo Warp's record: its version, warp-lang's, float32, and the device used."""
    wp, _ = _import()
    version = (
        f"mujoco-warp {importlib.metadata.version('mujoco-warp')}, "
        f"warp-lang {importlib.metadata.version('warp-lang')}"
    )
    return EngineInfo("warp", version, PRECISION, str(_device(wp)))


def _import() -> tuple[Any, Any]:
    """(warp, mujoco_warp), initialised quietly; ValidateError without the extra."""
    require()
    import warp as wp

    # Warp prints a banner and each kernel module it compiles or loads; the harness's
    # output is its verdict, so Warp is kept quiet.
    wp.config.quiet = True
    # Without a GPU Warp also says on stderr that it found no CUDA driver: expected here.
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        wp.init()
    import mujoco_warp as mjw

    return wp, mjw


def _device(wp: Any) -> Any:
    """The first CUDA device when there is one (MuJoCo Warp's own target), else the CPU."""
    return wp.get_device("cuda:0") if wp.get_cuda_device_count() > 0 else wp.get_device("cpu")


def simulate(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrl: FloatArray,
    *,
    dt: float,
    integrator: str,
) -> Rollout:
    """Runs MuJoCo Warp open loop over precomputed controls, each row held over its step.

    Args:
        model: The compiled arm; its timestep and integrator are set on a copy.
        qpos0: Initial joint angles [rad], shape (2,).
        qvel0: Initial joint rates [rad/s], shape (2,).
        ctrl: Motor controls [N*m], shape (n, nu); row k acts on step k.
        dt: Timestep in [s].
        integrator: One of "euler", "implicitfast", "rk4".
    """
    if ctrl.ndim != 2 or ctrl.shape[1] != model.nu:
        raise ValueError(f"ctrl must have shape (n, {model.nu}), got {ctrl.shape}")
    return simulate_batch(model, qpos0, qvel0, ctrl[None], dt=dt, integrator=integrator)[0]


def simulate_batch(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrl: FloatArray,
    *,
    dt: float,
    integrator: str,
) -> tuple[Rollout, ...]:
    """Several held-control runs of one length and dt, one per Warp world, one launch a step.

    Args:
        model: The compiled arm.
        qpos0: Initial joint angles [rad], shape (2,).
        qvel0: Initial joint rates [rad/s], shape (2,).
        ctrl: Motor controls [N*m], shape (b, n, nu); ctrl[i, k] acts on step k of run i.
        dt: Timestep in [s].
        integrator: One of "euler", "implicitfast", "rk4".

    Returns:
        One Rollout per world. Warp raises no MuJoCo warnings (it does not reset a bad
        state): a diverging run shows as NaN or huge rows, which the Rollout finds.
    """
    if integrator not in _INTEGRATORS:
        raise ValueError(f"integrator must be one of {_INTEGRATORS}, got {integrator!r}")
    if ctrl.ndim != 3 or ctrl.shape[2] != model.nu:
        raise ValueError(f"ctrl must have shape (b, n, {model.nu}), got {ctrl.shape}")
    wp, mjw = _import()
    run_model = copy.copy(model)
    run_model.opt.timestep = dt
    run_model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    nworld, n = ctrl.shape[0], ctrl.shape[1]
    data = mujoco.MjData(run_model)
    data.qpos[:], data.qvel[:] = qpos0, qvel0
    qpos = np.empty((nworld, n + 1, run_model.nq))
    qvel = np.empty((nworld, n + 1, run_model.nv))
    with wp.ScopedDevice(_device(wp)), contextlib.redirect_stdout(io.StringIO()):
        m = mjw.put_model(run_model)
        d = mjw.put_data(run_model, data, nworld=nworld)
        # The controls go to the device once, in float32 (what Warp holds them in); each
        # step copies its row into d.ctrl on the device, no host round trip.
        ctrl_dev = wp.array(np.ascontiguousarray(ctrl.transpose(1, 0, 2)), dtype=wp.float32)
        qpos[:, 0], qvel[:, 0] = d.qpos.numpy(), d.qvel.numpy()
        qpos_dev = wp.zeros((n, nworld, run_model.nq), dtype=wp.float32)
        qvel_dev = wp.zeros((n, nworld, run_model.nv), dtype=wp.float32)
        for k in range(n):
            wp.copy(d.ctrl, ctrl_dev[k])
            mjw.step(m, d)
            wp.copy(qpos_dev[k], d.qpos)
            wp.copy(qvel_dev[k], d.qvel)
        qpos[:, 1:] = qpos_dev.numpy().transpose(1, 0, 2)
        qvel[:, 1:] = qvel_dev.numpy().transpose(1, 0, 2)
    t = dt * np.arange(n + 1, dtype=float)
    return tuple(
        Rollout(
            t=t,
            qpos=qpos[i],
            qvel=qvel[i],
            site=site_positions(run_model, qpos[i]),
            warnings=(),
        )
        for i in range(nworld)
    )


def inverse(
    model: mujoco.MjModel, qpos: FloatArray, qvel: FloatArray, qacc: FloatArray
) -> FloatArray:
    """`mjw.inverse` over states, one state per Warp world, in one launch.

    Args:
        model: The compiled arm.
        qpos: Joint angles [rad], shape (n, nq).
        qvel: Joint rates [rad/s], shape (n, nv).
        qacc: Joint accelerations [rad/s^2], shape (n, nv).

    Returns:
        The generalised force that produces qacc at each state (qfrc_inverse) [N*m],
        shape (n, nv), read back from float32.
    """
    wp, mjw = _import()
    n = len(qpos)
    with wp.ScopedDevice(_device(wp)), contextlib.redirect_stdout(io.StringIO()):
        m = mjw.put_model(model)
        d = mjw.make_data(model, nworld=n)
        d.qpos.assign(np.asarray(qpos, dtype=np.float32))
        d.qvel.assign(np.asarray(qvel, dtype=np.float32))
        d.qacc.assign(np.asarray(qacc, dtype=np.float32))
        mjw.inverse(m, d)
        return d.qfrc_inverse.numpy().astype(float)
