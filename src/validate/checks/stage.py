"""A stage of a run: one family of checks, computed from the run's shared evidence.

The pipeline builds the :class:`Evidence` once (the plan, the engines' models and the
three torque computations on the plan's states, the simulation) and then loops over its
stages, as mink's `solve_ik` loops over tasks::

    for stage in STAGES:
        result = stage.run(evidence)
        checks += stage.checks(result, evidence)

A subclass of :class:`Stage` implements `run` (compute, return a result record) and
`checks` (judge the result: value, tolerance, verdict); where the report shows the result
itself, `field` names the :class:`validate.results.Results` field that keeps it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    # Annotations only: the results (which the report reads) import the stages' records,
    # and must load without MuJoCo or Pinocchio.
    from validate.arm.closed_form import TorqueParts
    from validate.arrays import FloatArray
    from validate.checks.check import Check
    from validate.engines import mujoco_model, mujoco_sim, pinocchio_model
    from validate.engines.engine import Engine
    from validate.engines.mujoco_arm import ArmFacts
    from validate.task.plan import Plan
    from validate.task.scenario import Scenario


@dataclass(frozen=True)
class Rerun:
    """The run repeated at a finer timestep, for solution verification.

    Attributes:
        dt: Its timestep [s], dt/2 or dt/4 of the run's.
        ctrl: The analytic torque of each of its steps' midpoints [N*m], shape (n, 2).
        rollout: MuJoCo driven open loop by `ctrl`.
    """

    dt: float
    ctrl: FloatArray
    rollout: mujoco_sim.Rollout


@dataclass(frozen=True)
class Evidence:
    """What every stage may read: computed once per run.

    Attributes:
        scenario: The task and the arm the model must encode.
        facts: What the compiled model says (its arm drives the torques and the plan).
        plan: Step grid, cross-check states and held controls.
        model: MuJoCo's compiled arm.
        pin_model: Pinocchio's model of MuJoCo's compiled arm (its gravity and armature).
        parts: The book's torques (3.14)/(3.21) on the plan's states, by named part.
        tau_rnea: Pinocchio's RNEA on the same states [N*m], shape (n, 2).
        tau_mujoco: MuJoCo's `mj_inverse` on the same states [N*m], shape (n, 2).
        inverse_warnings: MuJoCo warnings of the `mj_inverse` pass.
        rollout: MuJoCo driven open loop by the plan's held controls.
        reruns: The same at dt/2 and dt/4.
        engine: What simulated and computed `tau_mujoco` (MuJoCo C or MuJoCo Warp):
            the checks take the bounds of the precision it reports (`float32`).
        study_runs: On Warp, the quick study's worlds of the run's integrator, run as
            more worlds of the run's own launch, by integrator (empty otherwise).
    """

    scenario: Scenario
    facts: ArmFacts
    plan: Plan
    model: mujoco_model.Model
    pin_model: pinocchio_model.Model
    parts: TorqueParts
    tau_rnea: FloatArray
    tau_mujoco: FloatArray
    inverse_warnings: tuple[str, ...]
    rollout: mujoco_sim.Rollout
    reruns: tuple[Rerun, Rerun]
    engine: Engine
    study_runs: Mapping[str, tuple[mujoco_sim.Rollout, ...]] = field(default_factory=dict)

    @property
    def float32(self) -> bool:
        """Whether the engine computes in float32, as it reports (MuJoCo Warp)."""
        return self.engine.float32

    @property
    def tau_analytic(self) -> FloatArray:
        """The book's total torques on the plan's states [N*m], shape (n, 2)."""
        return self.parts.total


class Stage:
    """One family of checks. Subclasses implement `run` and `checks`.

    Attributes:
        field: The Results field that keeps `run`'s result for the report and the JSON,
            or None when the checks say all there is.
    """

    field: ClassVar[str | None] = None

    def run(self, evidence: Evidence) -> Any:
        """Computes what the checks judge, from the evidence alone."""
        raise NotImplementedError

    def checks(self, result: Any, evidence: Evidence) -> tuple[Check, ...]:
        """The checks of `result`, in the order the report lists them."""
        raise NotImplementedError
