"""The book-style table's columns, defined once for the terminal and the page."""

from __future__ import annotations

import math
from dataclasses import dataclass

_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class Column:
    """A column of the book-style table.

    Attributes:
        key: The field of :class:`validate.results.TableRow` it shows (SI units, radians).
        symbol: Its heading on the page, as the book writes it.
        unit: The unit it is shown in, ASCII ("deg/s^2", "N*m").
        scale: Factor from the row's SI value to `unit`.
        decimals: Digits after the point.
        width: Characters in the terminal table.
    """

    key: str
    symbol: str
    unit: str
    scale: float
    decimals: int
    width: int


# Degrees for people, as the book prints its tables; SI units elsewhere.
TABLE_COLUMNS = (
    Column("t", "t", "s", 1.0, 2, 6),
    Column("y", "y", "m", 1.0, 4, 7),
    Column("theta1", "θ1", "deg", _DEG, 3, 9),
    Column("theta2", "θ2", "deg", _DEG, 3, 9),
    Column("omega1", "ω1", "deg/s", _DEG, 3, 9),
    Column("omega2", "ω2", "deg/s", _DEG, 3, 9),
    Column("alpha1", "α1", "deg/s^2", _DEG, 2, 9),
    Column("alpha2", "α2", "deg/s^2", _DEG, 2, 9),
    Column("tau1", "τ1", "N*m", 1.0, 3, 9),
    Column("tau2", "τ2", "N*m", 1.0, 3, 9),
)
