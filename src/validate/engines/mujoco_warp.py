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
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines.mujoco_arm import SITE_NAME
from validate.engines.mujoco_sim import site_positions
from validate.engines.native import native_stderr_held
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


def require(*, what: str = "--engine warp") -> None:
    """Refuses `what` (a command or option that needs Warp) without the extra, with the
    command that installs it, and beside a MuJoCo of another release.

    Raises:
        ValidateError: one line naming the install command, or both versions and the
            command that installs a matched pair.
    """
    if not available():
        raise ValidateError(f"{what} needs MuJoCo Warp, which is not installed: run {INSTALL}")
    mismatch = version_mismatch(mujoco.__version__, importlib.metadata.version("mujoco-warp"))
    if mismatch is not None:
        raise ValidateError(f"{what}: {mismatch}")


def _release(version: str) -> tuple[str, ...]:
    """A version's release, major and minor: "4.2.0" -> ("4", "2")."""
    return tuple(version.split("+")[0].split(".")[:2])


def version_mismatch(mujoco_version: str, warp_version: str) -> str | None:
    """Why this mujoco and mujoco-warp cannot run together, or None when they can.

    MuJoCo Warp reads the compiled MjModel's fields as they are in its own release of
    MuJoCo: mujoco-warp 4.0.0 beside mujoco 4.2.0 dies in `put_model` on a field 4.2 has
    renamed. Each mujoco-warp release is made with the MuJoCo of the same major.minor
    (4.0.0 with 4.0.x, 4.2.0 with 4.2.x), so that is the pair accepted here.
    """
    if _release(mujoco_version) == _release(warp_version):
        return None
    return (
        f"mujoco {mujoco_version} and mujoco-warp {warp_version} are not a matched pair "
        f"(MuJoCo Warp runs on the MuJoCo of its own release): run {tested_pair_install()}"
    )


def tested_pair_install() -> str:
    """The pip command that installs the warp extra's pinned mujoco, mujoco-warp and
    warp-lang, read from this package's own metadata (pyproject.toml's `warp` extra)."""
    try:
        requires = importlib.metadata.requires("validate") or []
    except importlib.metadata.PackageNotFoundError:  # run from a source tree
        return INSTALL
    pins = sorted(
        (
            r.split(";")[0].replace(" ", "")
            for r in requires
            if _WARP_EXTRA.search(r) and "==" in r.split(";")[0]
        ),
        key=lambda pin: pin.split("==")[0],  # by name: mujoco before mujoco-warp
    )
    return "pip install " + " ".join(f"'{p}'" for p in pins) if pins else INSTALL


# The marker of a requirement of the warp extra, as metadata writes it: extra == 'warp'.
_WARP_EXTRA = re.compile(r"""extra\s*==\s*["']warp["']""")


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
    try:
        import warp as wp

        # Warp prints a banner and each kernel module it compiles or loads; the harness's
        # output is its verdict, so Warp is kept quiet.
        config: Any = wp.config  # typed loosely: warp's stubs do not list every setting
        config.quiet = True
        # Without a GPU Warp's native library also says on stderr that it found no CUDA
        # driver, which is expected here: the device used is recorded instead (`info`).
        # The line is written below Python, so file descriptor 2 itself is held.
        with contextlib.redirect_stdout(io.StringIO()), native_stderr_held():
            wp.init()
        import mujoco_warp as mjw
    except Exception as exc:  # an engine that cannot start is bad input, not a FAIL
        raise ValidateError(f"MuJoCo Warp could not start ({_reason(exc)}): {_REINSTALL}") from exc
    return wp, mjw


_REINSTALL = f"reinstall it with {INSTALL} in a fresh venv"


def _reason(exc: BaseException) -> str:
    """An exception as one line: its type and the first line of its message."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _put_model(mjw: Any, model: mujoco.MjModel) -> Any:
    """`mjw.put_model`, its failures (a feature Warp lacks, a field it cannot read) as one
    line: the engine could not be set up for this model, which no check can judge."""
    try:
        return mjw.put_model(model)
    except Exception as exc:
        raise ValidateError(f"MuJoCo Warp cannot run this model ({_reason(exc)})") from exc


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
    if ctrl.ndim != 3 or ctrl.shape[2] != model.nu:
        raise ValueError(f"ctrl must have shape (b, n, {model.nu}), got {ctrl.shape}")
    return _run(model, qpos0, qvel0, list(ctrl), [dt] * len(ctrl), integrator)


def simulate_refined(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrls: Sequence[FloatArray],
    *,
    dts: Sequence[float],
    integrator: str,
    site: str = SITE_NAME,
    axes: int = 2,
) -> tuple[Rollout, ...]:
    """The same task at several timesteps (e.g. dt, dt/2, dt/4), one world each, in one run.

    Warp's option `timestep` is per world, so the runs step together: one launch a step
    for all of them, as many steps as the finest needs. A coarser world's rows past its
    own end are dropped (it steps on with its last control held, which changes nothing
    kept). On the CPU device a step of 3 worlds costs about what one world's does, so
    dt, dt/2 and dt/4 cost 4 n steps instead of 7 n.

    Args:
        model: The compiled arm.
        qpos0, qvel0: Initial state [rad], [rad/s], shape (2,).
        ctrls: Each run's held controls [N*m], shape (n_i, nu).
        dts: Each run's timestep [s], as many as `ctrls`.
        integrator: One of "euler", "implicitfast", "rk4".
        site, axes: The site whose first `axes` coordinates each Rollout records (the
            book's end effector (x, y) by default).
    """
    if len(ctrls) != len(dts):
        raise ValueError(f"{len(ctrls)} control sequences for {len(dts)} timesteps")
    return _run(model, qpos0, qvel0, list(ctrls), list(dts), integrator, site=site, axes=axes)


def _run(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrls: list[FloatArray],
    dts: list[float],
    integrator: str,
    *,
    site: str = SITE_NAME,
    axes: int = 2,
) -> tuple[Rollout, ...]:
    """World i runs ctrls[i] (shape (n_i, nu)) at dts[i]; all step together."""
    if integrator not in _INTEGRATORS:
        raise ValueError(f"integrator must be one of {_INTEGRATORS}, got {integrator!r}")
    for c in ctrls:
        if c.ndim != 2 or c.shape[1] != model.nu:
            raise ValueError(f"ctrl must have shape (n, {model.nu}), got {c.shape}")
    wp, mjw = _import()
    run_model = copy.copy(model)
    run_model.opt.timestep = dts[0]
    run_model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    nworld, n = len(ctrls), max(len(c) for c in ctrls)
    # Each world's controls padded to n rows by holding its last one (rows never kept).
    padded = np.stack([np.concatenate([c, np.repeat(c[-1:], n - len(c), axis=0)]) for c in ctrls])
    data = mujoco.MjData(run_model)
    data.qpos[:], data.qvel[:] = qpos0, qvel0
    qpos = np.empty((nworld, n + 1, run_model.nq))
    qvel = np.empty((nworld, n + 1, run_model.nv))
    with wp.ScopedDevice(_device(wp)), contextlib.redirect_stdout(io.StringIO()):
        m = _put_model(mjw, run_model)
        if len(set(dts)) > 1:
            m.opt.timestep = wp.array(np.asarray(dts), dtype=wp.float32)
        d = mjw.put_data(run_model, data, nworld=nworld)
        # The controls go to the device once, in float32 (what Warp holds them in); each
        # step copies its row into d.ctrl on the device, no host round trip.
        ctrl_dev = wp.array(np.ascontiguousarray(padded.transpose(1, 0, 2)), dtype=wp.float32)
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
    runs = []
    for i, (c, dt) in enumerate(zip(ctrls, dts, strict=True)):
        rows = len(c) + 1
        q, qd = qpos[i, :rows], qvel[i, :rows]
        t = dt * np.arange(rows, dtype=float)
        runs.append(
            Rollout(
                t=t,
                qpos=q,
                qvel=qd,
                site=site_positions(run_model, q, site=site, axes=axes),
                warnings=(),
            )
        )
    return tuple(runs)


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
        m = _put_model(mjw, model)
        d = mjw.make_data(model, nworld=n)
        d.qpos.assign(np.asarray(qpos, dtype=np.float32))
        d.qvel.assign(np.asarray(qvel, dtype=np.float32))
        d.qacc.assign(np.asarray(qacc, dtype=np.float32))
        mjw.inverse(m, d)
        return d.qfrc_inverse.numpy().astype(float)
