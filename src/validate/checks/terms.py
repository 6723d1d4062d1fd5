"""Term by term: the mass matrix, velocity terms and gravity of (3.14)/(3.21) vs the engines.

The book's M, c and G are :func:`validate.arm.closed_form.terms`. The engines give the
same three terms from the model file: Pinocchio's `crba`, `nonLinearEffects` and
`computeGeneralizedGravity`, MuJoCo's `qM`, `qfrc_bias` and gravity alone; MuJoCo also adds
passive forces, which the book has none of.

The analytic terms use the scenario's declared parameters and the engines the model's,
so a model that is not the book's arm fails the term it spoils, and the detail names
the parameter or switch that explains it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.arm import closed_form
from validate.arm.closed_form import DynamicsTerms
from validate.arm.params import UNITS, Arm
from validate.arrays import FloatArray
from validate.checks import audit, tolerances, tolerances_terms
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.torques import torque_scale
from validate.engines import mujoco_arm, mujoco_model, pinocchio_model
from validate.engines.mujoco_arm import ArmFacts
from validate.engines.mujoco_model import RoundTrip

# term key -> (label, unit, arm parameters it depends on).
TERMS = {
    "mass": ("mass matrix", "kg*m^2", ("l1", "l2", "m1", "m2")),
    "velocity": ("velocity terms", "N*m", ("l1", "l2", "m2")),
    "gravity": ("gravity term", "N*m", ("l1", "l2", "m1", "m2", "g")),
    "passive": ("passive forces", "N*m", ()),
}
# Switches of the model that enter a term although no arm parameter differs: judged at
# float64 round-off of quantities of order 1, like the model audit.
_ZERO = 1e-12


@dataclass(frozen=True)
class TermGap:
    """The largest disagreement of one term between the book and one engine.

    Attributes:
        term: A key of TERMS.
        engine: "Pinocchio" or "MuJoCo".
        max_abs: max |book - engine| over the states, in the term's unit.
        entry: Where it is largest: "M11", "M12", "M22", "tau1" or "tau2".
        t: When it is largest [s].
    """

    term: str
    engine: str
    max_abs: float
    entry: str
    t: float


@dataclass(frozen=True)
class TermsComparison:
    """Every term against both engines, and MuJoCo's forward -> inverse round trip.

    Attributes:
        gaps: One TermGap per (term, engine) compared.
        n_states: How many states were compared.
        round_trip: max |mj_inverse(mj_forward(tau)) - tau| [N*m].
        round_trip_qacc: max |mj_forward's qacc - commanded alpha| [rad/s^2].
        actuator_gap: max |qfrc_actuator - ctrl| [N*m]: 0 for gear-1 torque motors.
        torque_scale: The largest magnitude among the book's tau, M alpha, c and G [N*m]:
            the size of the torques' round-off.
        mass_scale: The largest entry of the book's M [kg*m^2].
        condition: The largest 2-norm condition number of the book's M over the states.
    """

    gaps: tuple[TermGap, ...]
    n_states: int
    round_trip: float
    round_trip_qacc: float
    actuator_gap: float
    torque_scale: float
    mass_scale: float
    condition: float

    def for_term(self, term: str) -> tuple[TermGap, ...]:
        return tuple(g for g in self.gaps if g.term == term)

    def json_fields(self) -> dict[str, Any]:
        """The JSON form (see :func:`validate.results.jsonable`): each gap with its label."""
        return {
            "n_states": self.n_states,
            "gaps": [
                {
                    "term": g.term,
                    "label": TERMS[g.term][0],
                    "unit": TERMS[g.term][1],
                    "engine": g.engine,
                    "max_abs": g.max_abs,
                    "entry": g.entry,
                    "t": g.t,
                }
                for g in self.gaps
            ],
            "round_trip_n_m": self.round_trip,
            "round_trip_qacc_rad_s2": self.round_trip_qacc,
            "actuator_gap_n_m": self.actuator_gap,
            "torque_scale_n_m": self.torque_scale,
            "mass_scale_kg_m2": self.mass_scale,
            "mass_matrix_condition": self.condition,
        }


def compare(
    t: FloatArray,
    book: DynamicsTerms,
    engines: dict[str, DynamicsTerms],
    *,
    passive: FloatArray,
    tau: FloatArray,
    alpha: FloatArray,
    trip: RoundTrip,
) -> TermsComparison:
    """The gaps of every term between the book and each engine, and the round trip's.

    Args:
        t: State times [s], shape (n,).
        book: The analytic terms.
        engines: Engine name -> its terms, on the same states.
        passive: MuJoCo's passive forces [N*m], shape (n, 2); the book has none.
        tau: The torques sent through the round trip [N*m], shape (n, 2).
        alpha: The commanded joint accelerations [rad/s^2], shape (n, 2).
        trip: What MuJoCo made of tau.
    """
    gaps = []
    for engine, terms in engines.items():
        for term in ("mass", "velocity", "gravity"):
            gaps.append(_gap(term, engine, getattr(book, term), getattr(terms, term), t))
    gaps.append(_gap("passive", "MuJoCo", np.zeros_like(passive), passive, t))
    accelerating = (book.mass @ alpha[:, :, None])[:, :, 0]
    return TermsComparison(
        gaps=tuple(gaps),
        n_states=len(t),
        round_trip=float(np.abs(trip.qfrc_inverse - tau).max()),
        round_trip_qacc=float(np.abs(trip.qacc - alpha).max()),
        actuator_gap=float(np.abs(trip.qfrc_actuator - tau).max()),
        torque_scale=torque_scale(tau, accelerating, book.velocity, book.gravity),
        mass_scale=float(np.abs(book.mass).max()),
        condition=float(np.linalg.cond(book.mass).max()),
    )


def _gap(term: str, engine: str, book: FloatArray, other: FloatArray, t: FloatArray) -> TermGap:
    diff = np.abs(book - other).reshape(len(t), -1)
    k, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
    # M is symmetric: M21 is named by its upper twin.
    entry = ("M11", "M12", "M12", "M22")[j] if term == "mass" else f"tau{j + 1}"
    return TermGap(term, engine, float(diff[k, j]), entry, float(t[k]))


def explain(term: str, facts: ArmFacts, scenario: Arm) -> str:
    """What in the model makes `term` differ from the book's, as one clause.

    Args:
        term: A key of TERMS.
        facts: What the compiled model says.
        scenario: The parameters the arm must have.
    """
    causes = [
        f"the model's {key} is {getattr(facts.arm, key):.6g} {UNITS[key]}, the scenario's "
        f"{getattr(scenario, key):.6g} {UNITS[key]}"
        for key in TERMS[term][2]
        # The model audit's bound: the same decimal literals differ by a few ulp at most.
        if abs(getattr(facts.arm, key) - getattr(scenario, key))
        > tolerances.ARM_PARAMETERS.value * abs(getattr(scenario, key))
    ]
    if term != "passive":
        causes += audit.stray_masses(facts)
    if term == "mass":
        if any(abs(a) > _ZERO for a in facts.armature):
            causes.append(f"the joints have armature {facts.armature} kg*m^2")
        causes += audit.spread_masses(facts)
    if term == "gravity" and (abs(facts.gravity[0]) > _ZERO or abs(facts.gravity[2]) > _ZERO):
        causes.append(f"gravity {facts.gravity} is not along -y")
    if term == "passive":
        for name, values, unit in (
            ("damping", facts.damping, "N*m*s/rad"),
            ("stiffness", facts.stiffness, "N*m/rad"),
        ):
            if any(abs(v) > _ZERO for v in values):
                causes.append(f"the joints have {name} {values} {unit}")
        if facts.fluid > _ZERO:
            causes.append(f"fluid forces act (density/viscosity up to {facts.fluid:g})")
        causes.append("the book has no passive forces")
    return "; ".join(causes) if causes else "no parameter or switch of the model explains it"


def checks_of(comparison: TermsComparison, facts: ArmFacts, scenario: Arm) -> tuple[Check, ...]:
    """One check per term, naming the engine, entry and cause of the largest gap; and the
    round trip.

    Args:
        comparison: From :func:`compare`.
        facts: What the compiled model says (to explain a gap).
        scenario: The parameters the book's terms were evaluated with.
    """
    found = []
    for term, tol in term_tolerances(comparison).items():
        label, unit, _ = TERMS[term]
        gaps = comparison.for_term(term)
        worst = max(gaps, key=lambda g: g.max_abs)
        each = ", ".join(f"{g.engine} {g.max_abs:.2g}" for g in gaps)
        if worst.max_abs <= tol.value:
            detail = f"{each} {unit} over {comparison.n_states} states"
        else:
            detail = (
                f"{label} differs by {worst.max_abs:.3g} {unit} ({worst.engine}, {worst.entry} at "
                f"t = {worst.t:.3f} s): {explain(term, facts, scenario)}"
            )
        found.append(term_agreement(term, worst.max_abs, tol, detail=detail))
    trip = (
        f"mj_forward's qacc is within {comparison.round_trip_qacc:.2g} rad/s^2 of the "
        "commanded alpha"
    )
    trip_tol = tolerances_terms.round_trip_tolerance(comparison.torque_scale, comparison.condition)
    if comparison.actuator_gap > trip_tol.value:
        trip = (
            f"the motors' joint torque qfrc_actuator differs from ctrl by up to "
            f"{comparison.actuator_gap:.3g} N*m: gear {facts.gear}, gain {facts.gain}"
        )
    found.append(round_trip(comparison.round_trip, trip_tol, detail=trip))
    return tuple(found)


def term_tolerances(comparison: TermsComparison) -> dict[str, Tolerance]:
    """Each term's bound (a key of TERMS -> its Tolerance), from the problem's scales."""
    torque = comparison.torque_scale
    return {
        "mass": tolerances_terms.term_mass_tolerance(comparison.mass_scale),
        "velocity": tolerances_terms.term_torque_tolerance(torque),
        "gravity": tolerances_terms.term_torque_tolerance(torque),
        "passive": tolerances_terms.passive_tolerance(torque),
    }


_TERM_IDS = {
    "mass": CheckId.TERM_MASS,
    "velocity": CheckId.TERM_VELOCITY,
    "gravity": CheckId.TERM_GRAVITY,
    "passive": CheckId.TERM_PASSIVE,
}


def term_agreement(term: str, value: float, tol: Tolerance, *, detail: str) -> Check:
    """One term of tau = M alpha + c + G (or MuJoCo's passive forces): book vs the engines.

    Args:
        term: A key of TERMS.
    """
    label = TERMS[term][0].removesuffix(" term")
    return make_check(
        _TERM_IDS[term],
        value,
        tol,
        meaning=f"the {label} of the scenario's arm by the book (3.14)/(3.21) is the one "
        "Pinocchio and MuJoCo compute from the model"
        if term != "passive"
        else "MuJoCo adds no passive forces (damping, springs, fluid): the book has none",
        detail=detail,
    )


def round_trip(value: float, tol: Tolerance, *, detail: str) -> Check:
    """mj_forward with the torques, then mj_inverse of its qacc, gives the torques back.

    Args:
        value: max |mj_inverse(mj_forward(tau)) - tau| [N*m].
        tol: :func:`validate.checks.tolerances_terms.round_trip_tolerance` of the task.
    """
    return make_check(
        CheckId.ROUND_TRIP,
        value,
        tol,
        meaning="MuJoCo's forward and inverse dynamics of the model invert each other, and "
        "its motors apply ctrl as the joint torque",
        detail=detail,
    )


class TermsStage(Stage):
    """M, c, G and the passive forces of the book against both engines; the round trip."""

    field = "terms"

    def run(self, evidence: Evidence) -> TermsComparison:
        states, tau = evidence.plan.states, evidence.tau_analytic
        q, qd = states.theta, states.omega
        mj_terms, passive = mujoco_model.dynamics_terms(evidence.model, q, qd)
        pin_terms = pinocchio_model.dynamics_terms(evidence.pin_model, q, qd)
        return compare(
            states.t,
            closed_form.terms(q, qd, evidence.scenario.arm),
            {"Pinocchio": pin_terms, "MuJoCo": mj_terms},
            passive=passive,
            tau=tau,
            alpha=states.alpha,
            trip=mujoco_model.round_trip(
                evidence.model, q, qd, mujoco_arm.controls(evidence.model, tau)
            ),
        )

    def checks(self, result: TermsComparison, evidence: Evidence) -> tuple[Check, ...]:
        return checks_of(result, evidence.facts, evidence.scenario.arm)
