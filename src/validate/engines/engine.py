"""The simulator checked, behind one interface: MuJoCo C or MuJoCo Warp.

An engine implements what a run asks of the simulator, and reports what it is:

- `name`: "mujoco" (MuJoCo C) or "warp" (MuJoCo Warp), the `--engine` choice;
- `info()`: its version, precision and device, for the JSON and the page;
- `precision` ("float64" or "float32") and `float32`: the precision of its states and
  arithmetic. The round-off it implies is `unit_roundoff` (2^-53 for float64, 2^-24 for
  float32): every precision-dependent bound of the checks is chosen by what the engine
  reports here (:mod:`validate.checks.precision`), never by its name;
- `simulate_refined(...)`: the open-loop runs of one task at several timesteps (the run
  and its reruns at dt/2 and dt/4), each control row held over its step, as
  :class:`~validate.engines.runs.Rollout` records whose site is recomputed by MuJoCo C's
  forward kinematics (float64) from the recorded qpos;
- `inverse(...)`: the generalised forces that produce given accelerations at given
  states (MuJoCo's inverse dynamics), as a :class:`~validate.engines.mujoco_model.Inverse`;
- `require()`: refuses the engine, in one line, where it cannot run (Warp without the
  extra), before anything is read or written.

Both engines read the very compiled MjModel: Warp gets it through `mjw.put_model`.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import mujoco

from validate.arrays import FloatArray
from validate.engines import mujoco_model, mujoco_sim, mujoco_warp
from validate.engines.mujoco_arm import SITE_NAME
from validate.engines.mujoco_warp import EngineInfo
from validate.engines.runs import Rollout

# The `--engine` choices, MuJoCo C (the default) first.
NAMES = ("mujoco", "warp")


@dataclass(frozen=True)
class Engine:
    """A simulator behind the interface; subclasses are MuJoCo C's and MuJoCo Warp's.

    Attributes:
        name: The `--engine` choice. label: Its name in prose ("MuJoCo C").
        precision: "float64" or "float32", of its states and arithmetic.
        unit_roundoff: That precision's unit round-off (2^-53 or 2^-24).
        inverse_name: Its inverse-dynamics call, as a check names it.
    """

    name: ClassVar[str]
    label: ClassVar[str]
    precision: ClassVar[str]
    unit_roundoff: ClassVar[float]
    inverse_name: ClassVar[str]

    @property
    def float32(self) -> bool:
        """Whether its states are float32: the checks then take float32's bounds."""
        return self.precision == "float32"

    def require(self) -> None:
        """Refuses the engine where it cannot run (ValidateError, one line)."""

    def info(self) -> EngineInfo:
        raise NotImplementedError

    def simulate_refined(
        self,
        model: mujoco.MjModel,
        start: tuple[FloatArray, FloatArray],
        ctrls: Sequence[FloatArray],
        *,
        integrator: str,
        dts: Sequence[float],
        site: str = SITE_NAME,
        axes: int = 2,
    ) -> tuple[Rollout, ...]:
        """One open-loop run per (ctrls[i], dts[i]), all from the state `start`.

        Args:
            model: The compiled model (actuator order of ctrls' columns).
            start: The initial (qpos, qvel), shapes (nq,), (nv,).
            ctrls: Each run's controls, shape (n_i, nu); row k held over step k.
            dts: Each run's timestep [s]. integrator: "euler", "implicitfast" or "rk4".
            site, axes: The site whose first `axes` coordinates each Rollout records.
        """
        if len(ctrls) != len(dts):
            raise ValueError(f"{len(ctrls)} control sequences for {len(dts)} timesteps")
        return self._runs(Runs(model, start, list(ctrls), list(dts), integrator, site, axes))

    def _runs(self, r: Runs) -> tuple[Rollout, ...]:
        raise NotImplementedError

    def inverse(
        self, model: mujoco.MjModel, qpos: FloatArray, qvel: FloatArray, qacc: FloatArray
    ) -> mujoco_model.Inverse:
        """The generalised force producing `qacc` at each state (shapes (n, nv)): its
        tau [N*m], which states have contacts or constraints, MuJoCo's warnings."""
        return self._inverse(model, (qpos, qvel, qacc))

    def _inverse(self, model: mujoco.MjModel, states: States) -> mujoco_model.Inverse:
        raise NotImplementedError


# (qpos, qvel, qacc) of n states, shapes (n, nq), (n, nv), (n, nv).
States = tuple[FloatArray, FloatArray, FloatArray]


@dataclass(frozen=True)
class Runs:
    """What :meth:`Engine.simulate_refined` was asked, for an engine to run."""

    model: mujoco.MjModel
    start: tuple[FloatArray, FloatArray]
    ctrls: list[FloatArray]
    dts: list[float]
    integrator: str
    site: str
    axes: int


@dataclass(frozen=True)
class MujocoC(Engine):
    """MuJoCo C: float64, on the CPU, with MuJoCo's warnings; one run after another."""

    name: ClassVar[str] = "mujoco"
    label: ClassVar[str] = "MuJoCo C"
    precision: ClassVar[str] = "float64"
    unit_roundoff: ClassVar[float] = sys.float_info.epsilon / 2
    inverse_name: ClassVar[str] = "mj_inverse"

    def info(self) -> EngineInfo:
        return mujoco_warp.mujoco_c_info()

    def _runs(self, r: Runs) -> tuple[Rollout, ...]:
        return tuple(
            mujoco_sim.simulate(
                r.model, *r.start, c, dt=dt, integrator=r.integrator, site=r.site, axes=r.axes
            )
            for c, dt in zip(r.ctrls, r.dts, strict=True)
        )

    def _inverse(self, model: mujoco.MjModel, states: States) -> mujoco_model.Inverse:
        return mujoco_model.inverse(model, *states)


@dataclass(frozen=True)
class MujocoWarp(Engine):
    """MuJoCo Warp: float32, on a CUDA device when Warp finds one, else its CPU device.
    Its runs raise no MuJoCo warnings (Warp does not reset a bad state: a diverging run
    shows as NaN or huge rows, which its Rollout finds)."""

    name: ClassVar[str] = "warp"
    label: ClassVar[str] = "MuJoCo Warp"
    precision: ClassVar[str] = mujoco_warp.PRECISION
    unit_roundoff: ClassVar[float] = mujoco_warp.UNIT_ROUNDOFF
    inverse_name: ClassVar[str] = "mjw.inverse"

    def require(self) -> None:
        mujoco_warp.require()

    def info(self) -> EngineInfo:
        return mujoco_warp.info()

    def _runs(self, r: Runs) -> tuple[Rollout, ...]:
        # One Warp world per timestep, stepping together: one launch a step for all.
        return mujoco_warp.simulate_refined(
            r.model, *r.start, r.ctrls, dts=r.dts, integrator=r.integrator, site=r.site,
            axes=r.axes,
        )  # fmt: skip

    def _inverse(self, model: mujoco.MjModel, states: States) -> mujoco_model.Inverse:
        tau = mujoco_warp.inverse(model, *states)
        # Which states have contacts or other constraint rows is the model's geometry,
        # not the engine's arithmetic: counted by MuJoCo C on the same states.
        counted = mujoco_model.inverse(model, *states)
        return dataclasses.replace(counted, tau=tau, warnings=())


# MuJoCo C, the default engine; then every engine by its `--engine` choice.
DEFAULT: Engine = MujocoC()
ENGINES: dict[str, Engine] = {e.name: e for e in (DEFAULT, MujocoWarp())}


def get(name: str | Engine) -> Engine:
    """The engine of an `--engine` choice (an Engine as it is); refused in one line
    (ValidateError) where it cannot run."""
    if isinstance(name, Engine):
        name.require()
        return name
    if name not in ENGINES:
        raise ValueError(f"engine must be one of {NAMES}, got {name!r}")
    found = ENGINES[name]
    found.require()
    return found


def engine_settings(info: EngineInfo) -> dict[str, str]:
    """Which engine ran, under the keys of a run's settings (and a Warp study's JSON)."""
    return {
        "engine": info.engine,
        "engine_version": info.version,
        "precision": info.precision,
        "device": info.device,
    }
