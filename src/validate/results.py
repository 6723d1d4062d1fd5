"""Results of a run as frozen dataclasses, and their JSON form.

The CLI, the JSON writer and the report read only these. The JSON schema is documented
in the README; `series` holds the time series the report draws.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from validate.arm.params import Arm, BodyMass
from validate.arrays import Decimation, FloatArray, decimation
from validate.checks.check import Check
from validate.checks.tracking import Tracking
from validate.provenance import Environment

if TYPE_CHECKING:
    # Annotations only: the convergence study imports the engines, and results (read by
    # the report) must load without them.
    from validate.checks.energy import EnergyBalance
    from validate.checks.equations import EquationResult
    from validate.checks.study import ConvergenceStudy
    from validate.checks.terms import TermsComparison


class Command(StrEnum):
    """Which command wrote a results file: the top-level `command` of its JSON.

    `python -m validate compare` refuses two files of different commands; `example3a` is
    `run` of the shipped scenario of that name and writes the same JSON.
    """

    RUN = "run"
    CONVERGENCE = "convergence"
    ENGINES = "engines"
    CROSSCHECK = "crosscheck"
    CROSSCHECK_SWEEP = "crosscheck-sweep"  # crosscheck --erd all


@dataclass(frozen=True)
class TableRow:
    """One row of the book-style table, SI units and radians.

    `side` is "left" or "right" on the two rows at the switch time, else None.
    """

    t: float
    side: str | None
    y: float
    theta1: float
    theta2: float
    omega1: float
    omega2: float
    alpha1: float
    alpha2: float
    tau1: float
    tau2: float


@dataclass(frozen=True)
class Settings:
    """How the run was made.

    `switch_times` [s] are where the profile's acceleration jumps (0.5 s in Example 3A).
    """

    scenario: str
    title: str
    dt: float
    integrator: str
    elbow: str
    controls: str
    profile: str = "bang-bang"
    switch_times: tuple[float, ...] = ()
    # Which engine simulated and computed mj_inverse's torques: "mujoco" (MuJoCo C,
    # float64) or "warp" (MuJoCo Warp, float32), its version, precision and device.
    engine: str = "mujoco"
    engine_version: str = ""
    precision: str = "float64"
    device: str = "cpu"
    # The integrator and timestep [s] of the model file's own <option>, which the run's
    # (`integrator`, `dt`) replace; the terminal header names them when they differ.
    model_integrator: str | None = None
    model_timestep: float | None = None

    @property
    def model_options_replaced(self) -> bool:
        """Whether the model's own integrator or timestep differs from the run's."""
        if self.model_integrator is None or self.model_timestep is None:
            return False
        return self.model_integrator != self.integrator or self.model_timestep != self.dt


@dataclass(frozen=True)
class IdentifiedArm:
    """The book's arm as the harness read it from the model file, at q = 0.

    Attributes:
        arm: l1, l2, m1, m2, g identified by physics (engines.mujoco_arm.facts): the
            parameters that drive the plan, the book's torques and the table.
        masses: Every moving body with a mass or an inertia, in MuJoCo's body order: the
            bodies that carry m1 and m2 (`counts_as`), where they sit, how far off.
    """

    arm: Arm
    masses: tuple[BodyMass, ...]

    def carriers(self, counts_as: str) -> tuple[BodyMass, ...]:
        """The bodies with a mass that count as `counts_as` ("m1", "m2" or "neither")."""
        return tuple(b for b in self.masses if b.counts_as == counts_as and b.mass > 0)


@dataclass(frozen=True)
class Series:
    """Time series on the step grid, for figures; arrays have n = N + 1 rows.

    The JSON holds them at the rows of :attr:`decimation` (at most arrays.MAX_ROWS);
    `--series PATH.npz` writes every row.

    Attributes:
        t: Step times [s], shape (n,).
        p_cmd: Commanded end-effector position [m], shape (n, 2).
        p_sim: Simulated end-effector site position [m], shape (n, 2).
        p_elbow: Commanded position of joint 2 (the elbow, mass m1) [m], shape (n, 2),
            by forward kinematics of theta; the report draws the arm with it.
        cross_track: Signed error across the path [m], shape (n,).
        along_track: Signed error along the path [m], shape (n,).
        error: Norm of the error [m], shape (n,).
        theta, omega, alpha: Commanded joint motion, shape (n, 2).
        q_sim: Simulated joint angles [rad], shape (n, 2): the engine's recorded qpos,
            from which the page's animation of the arm is drawn.
        tau_analytic, tau_rnea, tau_mujoco: Torques [N*m] by (3.14)/(3.21), Pinocchio's
            RNEA and MuJoCo's mj_inverse, shape (n, 2).
        parts: The book's named parts of the analytic torque, each shape (n, 2).
    """

    t: FloatArray
    p_cmd: FloatArray
    p_sim: FloatArray
    p_elbow: FloatArray
    cross_track: FloatArray
    along_track: FloatArray
    error: FloatArray
    theta: FloatArray
    omega: FloatArray
    alpha: FloatArray
    q_sim: FloatArray
    tau_analytic: FloatArray
    tau_rnea: FloatArray
    tau_mujoco: FloatArray
    parts: dict[str, FloatArray]

    @functools.cached_property
    def decimation(self) -> Decimation:
        """The rows the JSON and the figures keep: at most arrays.MAX_ROWS, with the
        extremes of every column and of each pair of torques' difference among them."""
        # q_sim follows theta to within the tracking error: theta's extremes stand for it,
        # so its rows are the ones the JSON and the figures kept before it was recorded.
        columns = [a for name, a in self.arrays().items() if name not in ("t", "q_sim")]
        gaps = (
            self.tau_analytic - self.tau_rnea,
            self.tau_analytic - self.tau_mujoco,
            self.tau_rnea - self.tau_mujoco,
        )
        return decimation(len(self.t), [*columns, *gaps])

    def decimated(self) -> Series:
        """The series at the rows of :attr:`decimation` (itself when every row is kept)."""
        d = self.decimation
        if d.rows == d.of:
            return self
        k = d.index
        fields = {
            name: value[k]
            for name, value in ((f.name, getattr(self, f.name)) for f in dataclasses.fields(self))
            if name != "parts"
        }
        return Series(**fields, parts={name: v[k] for name, v in self.parts.items()})

    def arrays(self) -> dict[str, FloatArray]:
        """Every array, full length, by its name in the .npz (the book's parts as
        parts_NAME)."""
        plain = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        parts = plain.pop("parts")
        return {**plain, **{f"parts_{name}": v for name, v in parts.items()}}

    def json_fields(self) -> dict[str, Any]:
        """The JSON form: `decimation` (which rows are kept), then the arrays at those rows."""
        view = self.decimated()
        return {
            "decimation": self.decimation,
            **{f.name: getattr(view, f.name) for f in dataclasses.fields(view)},
        }


@dataclass(frozen=True)
class Results:
    """Everything a run found.

    `warnings` are findings that do not fail the run, such as a task beyond the book's
    |theta2| <= 90 deg assumption (validate.task.feasibility).
    """

    settings: Settings
    checks: tuple[Check, ...]
    table: tuple[TableRow, ...]
    tracking: Tracking
    environment: Environment
    series: Series
    identified: IdentifiedArm
    warnings: tuple[str, ...] = ()
    # The verification in depth: terms, printed equations, energy, convergence; None or ()
    # when not run.
    convergence: ConvergenceStudy | None = None
    energy: EnergyBalance | None = None
    terms: TermsComparison | None = None
    equations: tuple[EquationResult, ...] = ()

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`jsonable`), in the order the README documents."""
        return {
            "command": Command.RUN,
            "passed": self.passed,
            "settings": self.settings,
            "identified_arm": self.identified,
            "checks": self.checks,
            "warnings": self.warnings,
            "tracking": self.tracking,
            "table": self.table,
            "environment": self.environment,
            "series": self.series,
            "convergence": self.convergence,
            "energy": self.energy,
            "terms": self.terms,
            "equations": self.equations,
        }

    def series_arrays(self) -> dict[str, NDArray[Any]]:
        """Every row of every time series, for `--series PATH.npz` (docs/json.md lists them).

        The run's series by their JSON names (the book's parts as `parts_NAME`), the
        energy balance's as `energy_NAME`, and `dt` [s], a 0-d array.
        """
        arrays: dict[str, NDArray[Any]] = {"dt": np.array(self.settings.dt)}
        arrays |= self.series.arrays()
        if self.energy is not None:
            arrays |= {f"energy_{name}": v for name, v in self.energy.arrays().items()}
        return arrays

    def to_dict(self) -> dict[str, Any]:
        return jsonable(self)

    def to_json(self) -> str:
        return to_json(self)


@dataclass(frozen=True)
class StudyResults:
    """What `python -m validate convergence` found: the study, its checks, provenance.

    Attributes:
        scenario, title, elbow: The scenario studied.
        study: The errors and orders.
        checks: From :func:`validate.checks.convergence.checks_of`, then MuJoCo's warnings
            and the runs' stability.
        environment: Versions and the model file's hash.
        engine: On MuJoCo Warp, `engine`, `engine_version`, `precision` and `device`, as
            a run's Settings has them; None for MuJoCo C (its JSON as before).
    """

    scenario: str
    title: str
    elbow: str
    study: ConvergenceStudy
    checks: tuple[Check, ...]
    environment: Environment
    engine: dict[str, str] | None = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`jsonable`)."""
        return {
            "command": Command.CONVERGENCE,
            "passed": self.passed,
            "settings": {
                "scenario": self.scenario,
                "title": self.title,
                "elbow": self.elbow,
                **(self.engine or {}),
            },
            "checks": self.checks,
            "convergence": self.study,
            "environment": self.environment,
        }

    def to_json(self) -> str:
        return to_json(self)


def jsonable(x: Any) -> Any:
    """`x` in JSON's types: the one serializer of every result the harness writes.

    A record that chooses its JSON form says so with a `json_fields()` method, whose dict
    is serialized in turn; other dataclasses give their fields in order. Tuples and numpy
    arrays become lists, numpy scalars Python numbers, and a non-finite float null (JSON
    has no NaN or infinity).
    """
    view = getattr(x, "json_fields", None)
    if view is not None:
        return jsonable(view())
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: jsonable(getattr(x, f.name)) for f in dataclasses.fields(x)}
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, np.ndarray):
        # The per-element walk is for the non-finite entries; an array without any (the
        # common case, and most of a run's JSON) is its own list.
        if x.dtype.kind in "biu" or (x.dtype.kind == "f" and np.isfinite(x).all()):
            return x.tolist()
        return jsonable(x.tolist())
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return jsonable(x.item())
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else None
    return x


def to_json(x: Any) -> str:
    """The JSON text of `x` (see :func:`jsonable`), one space per indent level."""
    return json.dumps(jsonable(x), indent=1, allow_nan=False) + "\n"
