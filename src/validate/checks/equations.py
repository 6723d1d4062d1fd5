"""The book's printed equations (3.10)-(3.21) evaluated against RNEA, and their check.

The transcriptions are :mod:`validate.arm.printed_equations`; here each printed form (and
its correction, where one is given) is evaluated on the run's states and compared with
Pinocchio's RNEA.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from validate.arm.params import Arm
from validate.arm.printed_equations import EQUATIONS, Form, point_masses
from validate.arrays import FloatArray
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.torques import parts_scale


@dataclass(frozen=True)
class EquationResult:
    """One printed equation against RNEA.

    Attributes:
        id, printed, quantity, reading, corrected: As in PrintedEquation.
        consistent: Whether the equation as printed agrees with RNEA within `tolerance`.
        max_deviation: max |printed - RNEA| over the states and printed lines [N*m].
        corrected_max_deviation: The same for the corrected form, else None.
        tolerance: The bound of agreement [N*m].
    """

    id: str
    printed: str
    quantity: str
    reading: str
    consistent: bool
    max_deviation: float
    corrected: str | None
    corrected_max_deviation: float | None
    tolerance: float

    @property
    def accepted_deviation(self) -> float:
        """The deviation of the form the harness stands by: as printed if consistent."""
        if self.consistent or self.corrected_max_deviation is None:
            return self.max_deviation
        return self.corrected_max_deviation


def evaluate(
    theta: FloatArray,
    omega: FloatArray,
    alpha: FloatArray,
    arm: Arm,
    *,
    tau_rnea: FloatArray,
    tolerance: float,
) -> tuple[EquationResult, ...]:
    """Every printed equation (and its correction) against RNEA on the given states.

    Args:
        theta, omega, alpha: Joint motion, each shape (n, 2).
        arm: The parameters of the model RNEA ran on.
        tau_rnea: RNEA's torques on those states [N*m], shape (n, 2).
        tolerance: Largest deviation [N*m] for an equation to count as consistent.
    """
    p = point_masses(theta, omega, alpha, arm)
    reference = {
        "tau1": tau_rnea[:, 0],
        "tau2": tau_rnea[:, 1],
        "tau1 - tau2": tau_rnea[:, 0] - tau_rnea[:, 1],
    }

    def deviation(forms: tuple[Form, ...], quantity: str) -> float:
        return max(float(np.abs(f(p) - reference[quantity]).max()) for f in forms)

    results = []
    for eq in EQUATIONS:
        printed = deviation(eq.forms, eq.quantity)
        corrected = (
            None if eq.corrected_form is None else deviation((eq.corrected_form,), eq.quantity)
        )
        results.append(
            EquationResult(
                id=eq.id,
                printed=eq.printed,
                quantity=eq.quantity,
                reading=eq.reading,
                consistent=bool(printed <= tolerance),
                max_deviation=printed,
                corrected=eq.corrected,
                corrected_max_deviation=corrected,
                tolerance=tolerance,
            )
        )
    return tuple(results)


def check_of(results: tuple[EquationResult, ...], tol: Tolerance) -> Check:
    """The printed equations' verdict: the worst deviation among the forms stood by.

    An equation consistent as printed stands as printed; an inconsistent one by its
    corrected form; one without a correction by its printed deviation, which fails.
    `tol` is :func:`validate.checks.tolerances.equations_tolerance` of the task.
    """
    worst = max(results, key=lambda r: r.accepted_deviation)
    wrong = [r for r in results if not r.consistent]
    listed = ", ".join(f"{r.id} by {r.max_deviation:.3g} N*m" for r in wrong)
    uncorrected = [r.id for r in wrong if r.corrected_max_deviation is None]
    closed_forms = [r for r in results if r.id in ("(3.14)", "(3.21)")]
    if not wrong:
        detail = f"all {len(results)} agree with RNEA as printed"
    elif worst.accepted_deviation <= tol.value:
        detail = (
            f"as printed, {len(wrong)} of {len(results)} disagree with RNEA: {listed}; their "
            f"corrected forms agree (worst kept form {worst.id})"
        )
    elif any(not r.consistent for r in closed_forms):
        detail = (
            f"the kept forms disagree with RNEA by up to {worst.accepted_deviation:.3g} N*m "
            f"({worst.id}), and so do the closed forms (3.14)/(3.21): RNEA's model is not the "
            "book's point-mass arm (see the term checks)"
        )
    else:
        detail = f"as printed, {len(wrong)} of {len(results)} disagree with RNEA: {listed}" + (
            f"; no corrected form for {', '.join(uncorrected)}" if uncorrected else ""
        )
    return book_equations(worst.accepted_deviation, tol, detail=detail)


def book_equations(value: float, tol: Tolerance, *, detail: str) -> Check:
    """The book's printed (3.10)-(3.21), or their corrections, against RNEA."""
    return make_check(
        CheckId.BOOK_EQUATIONS,
        value,
        tol,
        meaning="every printed intermediate equation agrees with RNEA, or has a corrected "
        "form that does",
        detail=detail,
    )


class EquationsStage(Stage):
    """The book's printed (3.10)-(3.21), evaluated with the model's arm, against RNEA."""

    field = "equations"

    def run(self, evidence: Evidence) -> tuple[EquationResult, ...]:
        s = evidence.plan.states
        return evaluate(
            s.theta, s.omega, s.alpha, evidence.facts.arm,
            tau_rnea=evidence.tau_rnea, tolerance=_tolerance(evidence).value,
        )  # fmt: skip

    def checks(self, result: tuple[EquationResult, ...], evidence: Evidence) -> tuple[Check, ...]:
        return (check_of(result, _tolerance(evidence)),)


def _tolerance(evidence: Evidence) -> Tolerance:
    return tolerances.equations_tolerance(parts_scale(evidence.parts))
