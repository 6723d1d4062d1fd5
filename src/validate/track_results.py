"""`track`'s results: what was run, what was found, and its JSON (see docs/track.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from validate import provenance
from validate.arrays import Decimation, FloatArray, decimation
from validate.checks.check import Check, CheckId
from validate.checks.verification import Refinement
from validate.robot.feasibility import Feasibility


@dataclass(frozen=True)
class TrackSettings:
    """What was run. Angles in the URDF's joint order; `names` gives it."""

    robot: str
    urdf: str
    model: str
    frame: str
    names: tuple[str, ...]
    q0: tuple[float, ...]
    move: tuple[float, float, float]
    start: tuple[float, float, float]
    duration: float
    profile: str
    accel_time: float | None
    switch_times: tuple[float, ...]
    dt: float
    integrator: str
    controls: str
    equations: str
    active: tuple[str, ...]
    locked: tuple[str, ...]
    reach: float
    removed_actuators: tuple[str, ...]
    # Which engine simulated and computed the inverse dynamics (as a run's settings):
    # "mujoco" (MuJoCo C) or "warp" (MuJoCo Warp), its version, precision and device.
    engine: str = "mujoco"
    engine_version: str = ""
    precision: str = "float64"
    device: str = "cpu"


@dataclass(frozen=True)
class TrackSeries:
    """The run's time series on the step grid, decimated for the JSON and the page.

    Attributes:
        t: Step times [s]. error: Frame position error [m]. angle: Orientation error
            [rad]. theta: Joint angles, shape (n, nv). tau: RNEA's torques at the
            states [N*m] (n, nv); tau_crba_gap and tau_mj_gap their largest differences
            from CRBA's and mj_inverse's per state [N*m]. deviation: The position error
            in the line's axes (along it, across u, across w; CartesianLine.frame) [m],
            shape (n, 3).
    """

    t: FloatArray
    error: FloatArray
    angle: FloatArray
    theta: FloatArray
    tau: FloatArray
    tau_crba_gap: FloatArray
    tau_mj_gap: FloatArray
    deviation: FloatArray

    def decimation(self) -> Decimation:
        return decimation(len(self.t), [self.error, self.angle, self.tau_mj_gap])

    def json_fields(self) -> dict[str, Any]:
        kept = self.decimation()
        return {"decimation": kept, **{k: v[kept.index] for k, v in vars(self).items()}}


@dataclass(frozen=True)
class TrackResults:
    """Everything `track` found; `checks` decide `passed`."""

    settings: TrackSettings
    feasibility: Feasibility
    checks: tuple[Check, ...]
    max_error_m: float
    max_orientation_error_rad: float
    refinement: Refinement
    parity_verdict: str
    notes: tuple[str, ...]
    series: TrackSeries
    environment: provenance.Environment
    urdf_sha256: str

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def tracking_tolerance_m(self) -> float:
        """The tracking check's tolerance [m] (what the page draws the error against)."""
        return next(c.tolerance for c in self.checks if c.name == CheckId.TRACKING)

    def json_fields(self) -> dict[str, Any]:
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        r = self.refinement
        fields["observed_order_tracking"] = r.observed_order
        return {"command": "track", **fields, "passed": self.passed}
