"""The parameters of the book's two-link arm (section 3)."""

from __future__ import annotations

from dataclasses import dataclass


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
