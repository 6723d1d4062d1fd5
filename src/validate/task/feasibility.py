"""Can the arm follow the task? Reach, singularity margin, and the book's theta2 assumption.

Judged before anything is simulated, exactly, from the geometry of the segment. The
distance r of the end effector from joint 1 is convex along a straight segment, so its
largest value is at an end and its smallest at the segment's point closest to joint 1.
By the law of cosines, cos theta2 = (r^2 - l1^2 - l2^2) / (2 l1 l2) falls as r grows,
so |theta2| is smallest (nearest the stretched singularity theta2 = 0) where r is
largest and largest (nearest the folded one, theta2 = +-pi) where r is smallest.
Inverse kinematics at those three points, at the times the profile passes them, refuses
every infeasible task with the time and the point (:func:`validate.kinematics.inverse`).

The book (section 2, after (2.13)) assumes |theta2| <= 90 deg so that the matrix of
(2.13) can always be inverted. The harness does not need that assumption (it refuses only
within SINGULARITY_MARGIN_RAD of a singularity), so a task beyond it is a warning: it is
printed and recorded, not failed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from validate.arm import kinematics
from validate.task.scenario import Scenario

BOOK_THETA2_LIMIT_RAD = math.pi / 2


@dataclass(frozen=True)
class Feasibility:
    """What the geometry of the task says, for a task the arm can follow.

    Attributes:
        max_abs_theta2: Largest |theta2| over the move in [rad].
        warnings: One line each, for people and the JSON (e.g. the book's 90 deg bound).
    """

    max_abs_theta2: float
    warnings: tuple[str, ...]


def check(scenario: Scenario) -> Feasibility:
    """Refuses a task the arm cannot follow; warns where it leaves the book's assumption.

    Uses the scenario's declared arm (l1, l2): this runs before any model is read.

    Raises:
        ValidateError: a point outside the workspace, or within SINGULARITY_MARGIN_RAD of
            theta2 = 0 or +-pi, naming the time and the point.
    """
    path = scenario.path
    # The point of the segment nearest joint 1 (the origin): project -A on the direction.
    s_near = float(np.clip(-np.dot(path.start, path.direction), 0.0, path.length))
    t = np.array([0.0, path.time_at_distance(s_near), path.duration])
    samples = path.sample(t, side=1)
    theta = kinematics.inverse(samples.p, scenario.arm, elbow=scenario.elbow, t=t)
    abs_theta2 = np.abs(theta[:, 1])
    k = int(np.argmax(abs_theta2))
    warnings: list[str] = []
    if abs_theta2[k] > BOOK_THETA2_LIMIT_RAD:
        x, y = samples.p[k]
        # The signed angle of the branch the run uses (negative for elbow "neg"), so the
        # number matches the table and the plots; the bound itself is on |theta2|.
        warnings.append(
            f"theta2 reaches {math.degrees(theta[k, 1]):.2f} deg at t = {t[k]:.3f} s, point "
            f"({x:.4g}, {y:.4g}) m: beyond the book's |theta2| <= 90 deg assumption after "
            "(2.13); the harness's equations hold there, the book's restriction does not"
        )
    return Feasibility(
        max_abs_theta2=float(abs_theta2[k]),
        warnings=tuple(warnings),
    )
