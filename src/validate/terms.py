"""Term by term: the mass matrix, velocity terms and gravity of (3.14)/(3.21) vs the engines.

Regrouped, the book's torques are tau = M(theta) alpha + c(theta, omega) + G(theta):

    M11 = (m1 + m2) l1^2 + m2 l2^2 + 2 m2 l1 l2 c2     M12 = M21 = m2 l2^2 + m2 l1 l2 c2
    M22 = m2 l2^2
    c1 = -m2 l1 l2 s2 (omega2^2 + 2 omega1 omega2)      c2 = m2 l1 l2 s2 omega1^2
    G1 = (m1 + m2) g l1 c1 + m2 g l2 c12                G2 = m2 g l2 c12

They are not typed again here: column j of M is the book's accelerating part at alpha = the
j-th unit vector, c is its centrifugal plus Coriolis parts, G its gravitational part
(:func:`validate.analytic.torques`). The engines give the same three terms from the model
file: Pinocchio's `crba`, `nonLinearEffects` and `computeGeneralizedGravity`, MuJoCo's
`qM`, `qfrc_bias` and gravity alone; MuJoCo also adds passive forces, which the book has
none of.

The analytic terms use the scenario's declared parameters and the engines the model's,
so a model that is not the book's arm fails the term it spoils, and the detail names
the parameter or switch that explains it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate import analytic, checks
from validate.arrays import FloatArray
from validate.facts import ModelFacts
from validate.scenario import Arm

# term key -> (label, unit, arm parameters it depends on).
TERMS = {
    "mass": ("mass matrix", "kg*m^2", ("l1", "l2", "m1", "m2")),
    "velocity": ("velocity terms", "N*m", ("l1", "l2", "m2")),
    "gravity": ("gravity term", "N*m", ("l1", "l2", "m1", "m2", "g")),
    "passive": ("passive forces", "N*m", ()),
}
_UNITS = {"l1": "m", "l2": "m", "m1": "kg", "m2": "kg", "g": "m/s^2"}
# Switches of the model that enter a term although no arm parameter differs: judged at
# float64 round-off of quantities of order 1, like the model audit.
_ZERO = 1e-12


@dataclass(frozen=True)
class DynamicsTerms:
    """tau = M(q) qdd + c(q, qd) + G(q), evaluated state by state.

    Attributes:
        mass: Joint-space mass matrix M [kg*m^2], shape (n, 2, 2).
        velocity: Centrifugal and Coriolis torques c [N*m], shape (n, 2).
        gravity: Gravitational torques G [N*m], shape (n, 2).
    """

    mass: FloatArray
    velocity: FloatArray
    gravity: FloatArray


def analytic_terms(theta: FloatArray, omega: FloatArray, arm: Arm) -> DynamicsTerms:
    """M, c and G regrouped from the book's (3.14)/(3.21).

    Args:
        theta: Joint angles [rad], shape (n, 2).
        omega: Joint angular velocities [rad/s], shape (n, 2).
        arm: The parameters to evaluate them with.
    """
    zero = np.zeros_like(theta)
    columns = []
    for j in range(2):
        unit = np.zeros_like(theta)
        unit[:, j] = 1.0
        columns.append(analytic.torques(theta, zero, unit, arm).accelerating)
    parts = analytic.torques(theta, omega, zero, arm)
    return DynamicsTerms(
        mass=np.stack(columns, axis=2),
        velocity=parts.centrifugal + parts.coriolis,
        gravity=parts.gravitational,
    )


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
    """

    gaps: tuple[TermGap, ...]
    n_states: int
    round_trip: float
    round_trip_qacc: float
    actuator_gap: float

    def for_term(self, term: str) -> tuple[TermGap, ...]:
        return tuple(g for g in self.gaps if g.term == term)

    def to_dict(self) -> dict[str, Any]:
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
        }


@dataclass(frozen=True)
class RoundTrip:
    """MuJoCo's forward then inverse dynamics of given torques; arrays of shape (n, 2).

    Attributes:
        qacc: `mj_forward`'s joint acceleration for ctrl = tau [rad/s^2].
        qfrc_actuator: The joint force the actuators made of ctrl [N*m].
        qfrc_inverse: `mj_inverse` of that qacc: the joint force it takes [N*m].
    """

    qacc: FloatArray
    qfrc_actuator: FloatArray
    qfrc_inverse: FloatArray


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
    return TermsComparison(
        gaps=tuple(gaps),
        n_states=len(t),
        round_trip=float(np.abs(trip.qfrc_inverse - tau).max()),
        round_trip_qacc=float(np.abs(trip.qacc - alpha).max()),
        actuator_gap=float(np.abs(trip.qfrc_actuator - tau).max()),
    )


def _gap(term: str, engine: str, book: FloatArray, other: FloatArray, t: FloatArray) -> TermGap:
    diff = np.abs(book - other).reshape(len(t), -1)
    k, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
    # M is symmetric: M21 is named by its upper twin.
    entry = ("M11", "M12", "M12", "M22")[j] if term == "mass" else f"tau{j + 1}"
    return TermGap(term, engine, float(diff[k, j]), entry, float(t[k]))


def explain(term: str, facts: ModelFacts, scenario: Arm) -> str:
    """What in the model makes `term` differ from the book's, as one clause.

    Args:
        term: A key of TERMS.
        facts: What the compiled model says.
        scenario: The parameters the arm must have.
    """
    causes = [
        f"the model's {key} is {getattr(facts.arm, key):.6g} {_UNITS[key]}, the scenario's "
        f"{getattr(scenario, key):.6g} {_UNITS[key]}"
        for key in TERMS[term][2]
        # The model audit's bound: the same decimal literals differ by a few ulp at most.
        if abs(getattr(facts.arm, key) - getattr(scenario, key))
        > checks.ARM_PARAMETERS.value * abs(getattr(scenario, key))
    ]
    if term != "passive":
        if facts.m1_offset > _ZERO:
            causes.append(f"m1 is {facts.m1_offset:.3g} m from joint 2")
        if facts.m2_offset > _ZERO:
            causes.append(f"m2 is {facts.m2_offset:.3g} m from the end-effector site")
    if term == "mass":
        if any(abs(a) > _ZERO for a in facts.armature):
            causes.append(f"the joints have armature {facts.armature} kg*m^2")
        if facts.max_inertia > checks.PSEUDO_INERTIA_MAX:
            causes.append(f"the bodies have inertia up to {facts.max_inertia:.3g} kg*m^2")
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


def checks_of(
    comparison: TermsComparison, facts: ModelFacts, scenario: Arm
) -> tuple[checks.Check, ...]:
    """One check per term, naming the engine, entry and cause of the largest gap; and the
    round trip.

    Args:
        comparison: From :func:`compare`.
        facts: What the compiled model says (to explain a gap).
        scenario: The parameters the book's terms were evaluated with.
    """
    found = []
    for term, tol in (
        ("mass", checks.TERM_MASS),
        ("velocity", checks.TERM_TORQUE),
        ("gravity", checks.TERM_TORQUE),
        ("passive", checks.PASSIVE_FORCES),
    ):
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
        found.append(
            checks.term_agreement(label.removesuffix(" term"), worst.max_abs, tol, detail=detail)
        )
    trip = (
        f"mj_forward's qacc is within {comparison.round_trip_qacc:.2g} rad/s^2 of the "
        "commanded alpha"
    )
    if comparison.actuator_gap > checks.ROUND_TRIP.value:
        trip = (
            f"the motors' joint torque qfrc_actuator differs from ctrl by up to "
            f"{comparison.actuator_gap:.3g} N*m: gear {facts.gear}, gain {facts.gain}"
        )
    found.append(checks.round_trip(comparison.round_trip, detail=trip))
    return tuple(found)
