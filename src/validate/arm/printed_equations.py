"""The book's intermediate equations (3.10)-(3.21), transcribed as printed.

Section 3 reaches the torques a second way: forces on the point masses (3.2)/(3.3), then
their moments about the joints, (3.10)-(3.20). Each printed equation is transcribed here
with its text as the source prints it (LaTeX, symbols as printed), evaluated exactly as
printed on the Example 3A states, and compared with Pinocchio's RNEA. An equation that
disagrees gets a corrected form, which must agree; where the text is ambiguous the
reading is stated. MISPRINTED is the set of equations the transcription expects to
disagree as printed: the check holds what evaluation finds to it, so a transcription that
changes (a printed form that starts to agree, or one that stops) fails the check.

The closed forms (3.14) and (3.21) are transcribed here term by term as well, apart from
:mod:`validate.arm.closed_form` (nothing is imported from it), so a slip in either one
shows as a disagreement between the two routes and RNEA.

The accelerations of the masses, the book's (1.4) (end effector) and (1.7) (joint 2), are
not in the source excerpt; they are derived here from the forward kinematics by
differentiating twice:

    a1 = l1 (-s1 alpha1 - c1 omega1^2,  c1 alpha1 - s1 omega1^2)                   "(1.7)"
    a2 = a1 + l2 (-s12 (alpha1 + alpha2) - c12 (omega1 + omega2)^2,
                   c12 (alpha1 + alpha2) - s12 (omega1 + omega2)^2)                "(1.4)"

and the forces are (3.2) F2 = (m2 a2x, m2 (a2y + g)) and (3.3) F1 = (m1 a1x, m1 (a1y + g)).
Where an equation uses tau2 ((3.17)-(3.20)), tau2 is (3.10)'s, as the text says ("From
(3.10), the first term ... is simply tau2"), so each deviation is that equation's own.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from validate.arm.params import Arm
from validate.arrays import FloatArray


@dataclass(frozen=True)
class PointMasses:
    """Everything the moment equations are written in, per state; vectors shape (n, 2).

    Attributes:
        theta1, theta2, omega1, omega2, alpha1, alpha2: The joint motion, shape (n,).
        arm: Lengths, masses and g.
        r1: Origin to joint 2 (m1) [m].  r12: Joint 2 to the end effector [m].
        r2: Origin to the end effector (m2) [m].
        a1, a2: Accelerations of m1 and m2 [m/s^2], "(1.7)" and "(1.4)" above.
        F1, F2: Forces on m1 and m2 [N], (3.3) and (3.2).
    """

    theta1: FloatArray
    theta2: FloatArray
    omega1: FloatArray
    omega2: FloatArray
    alpha1: FloatArray
    alpha2: FloatArray
    arm: Arm
    r1: FloatArray
    r12: FloatArray
    r2: FloatArray
    a1: FloatArray
    a2: FloatArray
    F1: FloatArray
    F2: FloatArray

    @property
    def c1(self) -> FloatArray:
        return np.cos(self.theta1)

    @property
    def s1(self) -> FloatArray:
        return np.sin(self.theta1)

    @property
    def c2(self) -> FloatArray:
        return np.cos(self.theta2)

    @property
    def s2(self) -> FloatArray:
        return np.sin(self.theta2)

    @property
    def c12(self) -> FloatArray:
        return np.cos(self.theta1 + self.theta2)

    @property
    def s12(self) -> FloatArray:
        return np.sin(self.theta1 + self.theta2)


def point_masses(theta: FloatArray, omega: FloatArray, alpha: FloatArray, arm: Arm) -> PointMasses:
    """Positions, accelerations and forces of the point masses for joint motions (n, 2)."""
    theta1, theta2 = theta[:, 0], theta[:, 1]
    omega1, omega12 = omega[:, 0], omega[:, 0] + omega[:, 1]
    alpha1, alpha12 = alpha[:, 0], alpha[:, 0] + alpha[:, 1]
    s1, c1 = np.sin(theta1), np.cos(theta1)
    s12, c12 = np.sin(theta1 + theta2), np.cos(theta1 + theta2)
    r1 = arm.l1 * np.stack([c1, s1], axis=1)
    r12 = arm.l2 * np.stack([c12, s12], axis=1)
    a1 = arm.l1 * np.stack([-s1 * alpha1 - c1 * omega1**2, c1 * alpha1 - s1 * omega1**2], axis=1)
    a2 = a1 + arm.l2 * np.stack(
        [-s12 * alpha12 - c12 * omega12**2, c12 * alpha12 - s12 * omega12**2], axis=1
    )
    up = np.array([0.0, arm.g])
    return PointMasses(
        theta1=theta1,
        theta2=theta2,
        omega1=omega1,
        omega2=omega[:, 1],
        alpha1=alpha1,
        alpha2=alpha[:, 1],
        arm=arm,
        r1=r1,
        r12=r12,
        r2=r1 + r12,
        a1=a1,
        a2=a2,
        F1=arm.m1 * (a1 + up),  # (3.3)
        F2=arm.m2 * (a2 + up),  # (3.2)
    )


def moment(r: FloatArray, F: FloatArray) -> FloatArray:
    """(r x F) . a_z, the z component of the moment of F about the origin of r, shape (n,)."""
    return r[:, 0] * F[:, 1] - r[:, 1] * F[:, 0]


Form = Callable[[PointMasses], FloatArray]


def _tau2(p: PointMasses) -> FloatArray:
    return moment(p.r12, p.F2)  # (3.10)


# --- The printed equations, one form per printed line that is a value of the quantity. ---


def _eq_3_12(p: PointMasses) -> FloatArray:
    l2 = p.arm.l2
    return l2 * p.c12 * p.F2[:, 1] - l2 * p.s12 * p.F2[:, 0]


def _eq_3_13_printed(p: PointMasses) -> FloatArray:
    m2, l2, g = p.arm.m2, p.arm.l2, p.arm.g
    a2v = p.a2[:, 1]  # both "a_{2v}" read as a_{2y}
    return m2 * l2 * p.c12 * (a2v + g) - m2 * l2 * p.s12 * a2v


def _eq_3_13_corrected(p: PointMasses) -> FloatArray:
    m2, l2, g = p.arm.m2, p.arm.l2, p.arm.g
    return m2 * l2 * p.c12 * (p.a2[:, 1] + g) - m2 * l2 * p.s12 * p.a2[:, 0]


def _eq_3_14(p: PointMasses) -> FloatArray:
    # Term by term as printed; not a call into closed_form, so the two can disagree.
    l1, l2, m2, g = p.arm.l1, p.arm.l2, p.arm.m2, p.arm.g
    return (
        m2 * l1 * l2 * p.c2 * p.alpha1
        + m2 * l1 * l2 * p.s2 * p.omega1**2
        + m2 * l2**2 * (p.alpha1 + p.alpha2)
        + m2 * g * l2 * p.c12
    )


def _eq_3_15(p: PointMasses) -> FloatArray:
    return moment(p.r2, p.F2) + moment(p.r1, p.F1)


def _eq_3_16_first_line(p: PointMasses) -> FloatArray:
    return moment(p.r12, p.F2) + moment(p.r1, p.F2) + moment(p.r1, p.F1)


def _eq_3_16_second_line(p: PointMasses) -> FloatArray:
    return moment(p.r12, p.F2) + moment(p.r1, p.F1 + p.F2)


def _eq_3_17(p: PointMasses) -> FloatArray:
    return _tau2(p) + moment(p.r1, p.F1 + p.F2)


def _eq_3_18_first_line(p: PointMasses) -> FloatArray:
    return moment(p.r1, p.F1 + p.F2)


def _eq_3_18_second_line(p: PointMasses) -> FloatArray:
    l1, F = p.arm.l1, p.F1 + p.F2
    return l1 * p.c1 * F[:, 1] - l1 * p.s1 * F[:, 0]


def _eq_3_19(p: PointMasses, *, second: str = "c1") -> FloatArray:
    l1, F = p.arm.l1, p.F1 + p.F2
    trig = p.c1 if second == "c1" else p.s1
    return _tau2(p) + l1 * p.c1 * F[:, 1] - l1 * trig * F[:, 0]


def _eq_3_21(p: PointMasses) -> FloatArray:
    # Term by term as printed, the seven terms in the printed order.
    l1, l2, m1, m2, g = p.arm.l1, p.arm.l2, p.arm.m1, p.arm.m2, p.arm.g
    return (
        m2 * l2**2 * (p.alpha1 + p.alpha2)
        + m2 * l1 * l2 * p.c2 * (2 * p.alpha1 + p.alpha2)
        + (m1 + m2) * l1**2 * p.alpha1
        - m2 * l1 * l2 * p.s2 * p.omega2**2
        - 2 * m2 * l1 * l2 * p.s2 * p.omega1 * p.omega2
        + (m1 + m2) * g * l1 * p.c1
        + m2 * g * l2 * p.c12
    )


def _eq_3_20(p: PointMasses, *, second: str = "c1") -> FloatArray:
    l1, m1, m2, g = p.arm.l1, p.arm.m1, p.arm.m2, p.arm.g
    trig = p.c1 if second == "c1" else p.s1
    vertical = m1 * (p.a1[:, 1] + g) + m2 * (p.a2[:, 1] + g)
    horizontal = m1 * p.a1[:, 0] + m2 * p.a2[:, 0]
    return _tau2(p) + l1 * p.c1 * vertical - l1 * trig * horizontal


@dataclass(frozen=True)
class PrintedEquation:
    """One equation of the source text, transcribed.

    Attributes:
        id: The book's number, e.g. "(3.13)".
        printed: The text as the source prints it (LaTeX).
        quantity: What it gives: "tau1", "tau2" or "tau1 - tau2" [N*m].
        forms: One function per printed line that is a value of `quantity`.
        reading: How the printed text was read where it is ambiguous, else "".
        corrected: A corrected form's text, for an equation that is inconsistent as printed.
        corrected_form: Its evaluation.
    """

    id: str
    printed: str
    quantity: str
    forms: tuple[Form, ...]
    reading: str = ""
    corrected: str | None = None
    corrected_form: Form | None = None


EQUATIONS = (
    PrintedEquation(
        "(3.10)",
        r"\tau_2 = (\overline{\mathbf{r}}_{12} \times \overline{\mathbf{F}}_2) \cdot "
        r"\hat{\mathbf{a}}_z",
        "tau2",
        (_tau2,),
    ),
    PrintedEquation(
        "(3.12)",
        r"\tau_2 = \ell_2 \cos(\theta_1 + \theta_2) F_{2y} - \ell_2 \sin(\theta_1 + \theta_2) "
        r"F_{2x}",
        "tau2",
        (_eq_3_12,),
    ),
    PrintedEquation(
        "(3.13)",
        r"\tau_2 = m_2 \ell_2 c_{12} (a_{2v} + g) - m_2 \ell_2 s_{12} a_{2v}",
        "tau2",
        (_eq_3_13_printed,),
        reading="a_{2v} is no symbol of the text: both are read as a_{2y} (the first, added "
        "to g, can only be a_{2y}); read so, the second term is wrong",
        corrected=r"\tau_2 = m_2 \ell_2 c_{12} (a_{2y} + g) - m_2 \ell_2 s_{12} a_{2x}",
        corrected_form=_eq_3_13_corrected,
    ),
    PrintedEquation(
        "(3.14)",
        r"\tau_2 = m_2 \ell_1 \ell_2 c_2 \alpha_1 + m_2 \ell_1 \ell_2 s_2 \omega_1^2 + m_2 "
        r"\ell_2^2 (\alpha_1 + \alpha_2) + m_2 g \ell_2 c_{12}",
        "tau2",
        (_eq_3_14,),
    ),
    PrintedEquation(
        "(3.15)",
        r"\tau_1 = \left[(\overline{\mathbf{r}}_2 \times \overline{\mathbf{F}}_2) + "
        r"(\overline{\mathbf{r}}_1 \times \overline{\mathbf{F}}_1) \right] \cdot "
        r"\hat{\mathbf{a}}_z",
        "tau1",
        (_eq_3_15,),
    ),
    PrintedEquation(
        "(3.16)",
        r"\tau_{1} = \left[ (\overline{\mathbf{r}}_{12} \times \overline{\mathbf{F}}_{2}) + "
        r"(\overline{\mathbf{r}}_{1} \times \overline{\mathbf{F}}_{2}) + "
        r"(\overline{\mathbf{r}}_{1} \times \overline{\mathbf{F}}_{1}) \right] \cdot "
        r"\hat{\mathbf{a}}_{z} = (\overline{\mathbf{r}}_{12} \times \overline{\mathbf{F}}_{2}) "
        r"\cdot \hat{\mathbf{a}}_{z} + \left[ \overline{\mathbf{r}}_{1} \times "
        r"(\overline{\mathbf{F}}_{1} + \overline{\mathbf{F}}_{2}) \right] \cdot "
        r"\hat{\mathbf{a}}_{z}",
        "tau1",
        (_eq_3_16_first_line, _eq_3_16_second_line),
    ),
    PrintedEquation(
        "(3.17)",
        r"\tau_1 = \tau_2 + \left[\overline{r}_1 \times (\overline{F}_1 + \overline{F}_2)\right] "
        r"\cdot \hat{a}_z",
        "tau1",
        (_eq_3_17,),
    ),
    PrintedEquation(
        "(3.18)",
        r"\overline{r}_{1} \times (\overline{F}_{1} + \overline{F}_{2}) = \left[ \ell_{1} c_{1} "
        r"\hat{a}_{x} + \ell_{1} s_{1} \hat{a}_{y} \right] \times \left[(F_{1x} + F_{2x}) "
        r"\hat{a}_{x} + (F_{1y} + F_{2y}) \hat{a}_{y} \right] = \left[\ell_{1} c_{1} (F_{1y} + "
        r"F_{2y}) - \ell_{1} s_{1} (F_{1x} + F_{2x}) \right] \hat{a}_{z}",
        "tau1 - tau2",
        (_eq_3_18_first_line, _eq_3_18_second_line),
        reading="its a_z component is compared, which (3.17) makes tau1 - tau2",
    ),
    PrintedEquation(
        "(3.19)",
        r"\tau_1 = \tau_2 + \ell_1 c_1 (F_{1y} + F_{2y}) - \ell_1 c_1 (F_{1x} + F_{2x})",
        "tau1",
        (_eq_3_19,),
        corrected=r"\tau_1 = \tau_2 + \ell_1 c_1 (F_{1y} + F_{2y}) - \ell_1 s_1 (F_{1x} + F_{2x})",
        corrected_form=lambda p: _eq_3_19(p, second="s1"),
    ),
    PrintedEquation(
        "(3.20)",
        r"\tau_1 = \tau_2 + \ell_1 c_1 \left[ m_1(a_{1y} + g) + m_2(a_{2y} + g) \right] - "
        r"\ell_1 c_1 \left[ m_1 a_{1x} + m_2 a_{2x} \right]",
        "tau1",
        (_eq_3_20,),
        corrected=r"\tau_1 = \tau_2 + \ell_1 c_1 \left[ m_1(a_{1y} + g) + m_2(a_{2y} + g) "
        r"\right] - \ell_1 s_1 \left[ m_1 a_{1x} + m_2 a_{2x} \right]",
        corrected_form=lambda p: _eq_3_20(p, second="s1"),
    ),
    PrintedEquation(
        "(3.21)",
        r"\tau_{1} = m_{2}\ell_{2}^{2}(\alpha_{1} + \alpha_{2}) + m_{2}\ell_{1}\ell_{2}c_{2}"
        r"(2\alpha_{1} + \alpha_{2}) + (m_{1} + m_{2})\ell_{1}^{2}\alpha_{1} - m_{2}\ell_{1}"
        r"\ell_{2}s_{2}\omega_{2}^{2} - 2m_{2}\ell_{1}\ell_{2}s_{2}\omega_{1}\omega_{2} + "
        r"(m_{1} + m_{2}) g\ell_{1}c_{1} + m_{2}g\ell_{2}c_{12}",
        "tau1",
        (_eq_3_21,),
    ),
)

# The equations that, as printed, disagree with the point-mass arm's dynamics: each has a
# `corrected` form above. What the check expects to find, no more and no less.
MISPRINTED = frozenset({"(3.13)", "(3.19)", "(3.20)"})
