"""The book's printed equations (3.10)-(3.21) evaluated against RNEA, and their checks.

The transcriptions are :mod:`validate.arm.printed_equations`; here each printed form (and
its correction, where one is given) is evaluated on the run's states and compared with
Pinocchio's RNEA. Two checks: the set of equations that disagree as printed must be the
set the transcription expects (MISPRINTED), so a changed transcription fails; and the
forms the harness stands by (as printed, or corrected where a misprint is expected) must
agree with RNEA.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from validate.arm.params import Arm
from validate.arm.printed_equations import EQUATIONS, MISPRINTED, Form, point_masses
from validate.arrays import FloatArray
from validate.checks import tolerances_terms
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.torques import parts_scale


@dataclass(frozen=True)
class EquationResult:
    """One printed equation against RNEA.

    Attributes:
        id, printed, quantity, reading, corrected: As in PrintedEquation.
        consistent: Whether the equation as printed agrees with RNEA within `tolerance`.
        expected_misprint: Whether the transcription expects it to disagree (MISPRINTED).
        max_deviation: max |printed - RNEA| over the states and printed lines [N*m].
        corrected_max_deviation: The same for the corrected form, else None.
        tolerance: The bound of agreement [N*m].
    """

    id: str
    printed: str
    quantity: str
    reading: str
    consistent: bool
    expected_misprint: bool
    max_deviation: float
    corrected: str | None
    corrected_max_deviation: float | None
    tolerance: float

    @property
    def accepted_deviation(self) -> float:
        """The deviation of the form the harness stands by [N*m].

        The corrected form of an expected misprint, else the form as printed: chosen by
        what the transcription expects, not by what agrees, so a printed form that stops
        agreeing is judged as printed and fails.
        """
        if self.expected_misprint and self.corrected_max_deviation is not None:
            return self.corrected_max_deviation
        return self.max_deviation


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
                expected_misprint=eq.id in MISPRINTED,
                max_deviation=printed,
                corrected=eq.corrected,
                corrected_max_deviation=corrected,
                tolerance=tolerance,
            )
        )
    return tuple(results)


def check_of(results: tuple[EquationResult, ...], tol: Tolerance) -> tuple[Check, Check]:
    """The printed equations' two verdicts: the misprints found, and the forms stood by.

    `tol` is :func:`validate.checks.tolerances_terms.equations_tolerance` of the task.
    """
    return misprints_of(results), kept_forms_of(results, tol)


def misprints_of(results: tuple[EquationResult, ...]) -> Check:
    """The equations found to disagree as printed, held to the expected MISPRINTED.

    The value is the size of the symmetric difference: each equation that disagrees but
    is not expected to, or is expected to but agrees, counts one.
    """
    found = {r.id for r in results if not r.consistent}
    expected = {r.id for r in results if r.expected_misprint}
    new = [r for r in results if r.id in found - expected]
    gone = [r for r in results if r.id in expected - found]
    changes = [
        f"{r.id} now disagrees by {r.max_deviation:.3g} N*m (expected to agree)" for r in new
    ]
    changes += [
        f"{r.id} now agrees to {r.max_deviation:.3g} N*m (expected misprinted)" for r in gone
    ]
    if not changes:
        detail = (
            f"as printed, {len(found)} of {len(results)} disagree with RNEA, exactly those "
            f"expected: {', '.join(sorted(found))}"
        )
    else:
        detail = "; ".join(changes)
        if _model_differs(results):
            detail += (
                "; every form of a joint torque disagrees, its closed form (3.14) or (3.21) "
                "included: RNEA's model is not the book's point-mass arm (see the term checks)"
            )
        else:
            detail += ": a transcription changed, or the misprints expected are wrong"
    return make_check(
        CheckId.BOOK_EQUATIONS_MISPRINTS,
        len(found ^ expected),
        tolerances_terms.EQUATIONS_MISPRINTS,
        meaning="the printed equations that disagree with RNEA are exactly the misprints "
        "the transcription expects, (3.13), (3.19) and (3.20)",
        detail=detail,
    )


def kept_forms_of(results: tuple[EquationResult, ...], tol: Tolerance) -> Check:
    """The worst deviation from RNEA among the forms stood by.

    An expected misprint stands by its corrected form; every other equation as printed;
    an expected misprint without a correction by its printed deviation, which fails.
    """
    worst = max(results, key=lambda r: r.accepted_deviation)
    corrected = [r for r in results if r.expected_misprint and r.corrected is not None]
    uncorrected = [r.id for r in results if r.expected_misprint and r.corrected is None]
    listed = ", ".join(r.id for r in corrected)
    if worst.accepted_deviation <= tol.value:
        detail = (
            f"{len(results) - len(corrected)} of {len(results)} agree with RNEA as printed, "
            f"the corrected forms of {listed} agree (worst kept form {worst.id}, "
            f"{worst.accepted_deviation:.3g} N*m)"
        )
    elif _model_differs(results):
        detail = (
            f"the kept forms disagree with RNEA by up to {worst.accepted_deviation:.3g} N*m "
            f"({worst.id}), every form of a joint torque with them, its closed form (3.14) or "
            "(3.21) included: RNEA's model is not the book's point-mass arm (see the term checks)"
        )
    else:
        bad = [r for r in results if r.accepted_deviation > tol.value]
        detail = (
            "the kept forms of "
            + ", ".join(
                f"{r.id} ({'corrected' if r.expected_misprint and r.corrected else 'as printed'}, "
                f"{r.accepted_deviation:.3g} N*m)"
                for r in bad
            )
            + " disagree with RNEA"
            + (f"; no corrected form for {', '.join(uncorrected)}" if uncorrected else "")
        )
    return book_equations(worst.accepted_deviation, tol, detail=detail)


def _model_differs(results: tuple[EquationResult, ...]) -> bool:
    """Whether every printed form of tau1, or every one of tau2, disagrees with RNEA.

    The mark of a model that is not the book's point-mass arm: one slip of transcription
    changes one equation, while a different arm changes all the forms of a torque at once
    (the closed form (3.14) or (3.21) among them).
    """
    return any(
        all(not r.consistent for r in results if r.quantity == quantity)
        for quantity in ("tau1", "tau2")
    )


def book_equations(value: float, tol: Tolerance, *, detail: str) -> Check:
    """The book's printed (3.10)-(3.21), or their corrections, against RNEA."""
    return make_check(
        CheckId.BOOK_EQUATIONS,
        value,
        tol,
        meaning="every printed intermediate equation agrees with RNEA, or, where a misprint "
        "is expected, its corrected form does",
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
        return check_of(result, _tolerance(evidence))


def _tolerance(evidence: Evidence) -> Tolerance:
    return tolerances_terms.equations_tolerance(parts_scale(evidence.parts))
