"""The parameters of the book's two-link arm (section 3), and the bodies of a model that
carry its point masses."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Arm:
    """Parameters of the two-link point-mass arm of section 3.

    Attributes:
        l1: Link 1 length in [m].
        l2: Link 2 length in [m].
        m1: Point mass at joint 2, fixed to link 1, in [kg].
        m2: Point mass at the end effector in [kg].
        g: Gravitational acceleration along -y in [m/s^2].
    """

    l1: float
    l2: float
    m1: float
    m2: float
    g: float


# The parameters by name, with their units, in the order tables print them.
UNITS = {"l1": "m", "l2": "m", "m1": "kg", "m2": "kg", "g": "m/s^2"}


# What each point of the book's arm a body's mass can sit at counts for: m1 at joint 2,
# m2 at the end effector; on joint 1's axis a mass never moves and counts for neither.
COUNTS_AS = {"joint 2": "m1", "end effector": "m2", "joint 1": "neither"}


@dataclass(frozen=True)
class BodyMass:
    """One moving body of a model, placed at the point of the book's arm nearest its centre.

    Read from the compiled model by :func:`validate.engines.mujoco_arm.facts`; m1 is the
    sum of the masses at joint 2 and m2 of those at the end effector, however the file
    splits them over bodies or welds them to others.

    Attributes:
        body: The body's name ("body <id>" when it has none).
        mass: Its mass [kg].
        joint: The last joint it moves with: 1 (link 1) or 2 (link 2).
        at: The book's point it counts for: "joint 2" (m1), "end effector" (m2), or, for
            link 1 only, "joint 1" (on the base axis: it never moves).
        offset: Distance of its centre of mass from that point in the arm's plane [m].
        inertia: Largest principal inertia about its own centre [kg*m^2].
    """

    body: str
    mass: float
    joint: int
    at: str
    offset: float
    inertia: float

    @property
    def counts_as(self) -> str:
        """ "m1", "m2" or "neither" (on joint 1's axis), from :attr:`at`."""
        return COUNTS_AS[self.at]

    def json_fields(self) -> dict[str, Any]:
        """The JSON form: every field, then `counts_as`."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {**fields, "counts_as": self.counts_as}
