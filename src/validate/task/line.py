"""A straight line in space for a robot's frame: `track`'s path, with `run`'s profiles.

The frame's origin moves from p0 by the displacement d (length L = |d|) along
p(t) = p0 + s(t) d / L, s(t) one of :class:`validate.task.path.Profile`'s rest-to-rest
profiles; its orientation is held. The step grid (:func:`validate.task.plan.step_grid`)
needs only `duration` and `switch_times`, which this shares with the book's path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from validate.arrays import FloatArray
from validate.task.path import Profile


@dataclass(frozen=True)
class LineSamples:
    """The commanded motion of the frame's origin; each shape (n, 3) except t (n,).

    Attributes:
        t: Sample times [s]. p: Position [m]. v: Velocity [m/s]. a: Acceleration [m/s^2].
    """

    t: FloatArray
    p: FloatArray
    v: FloatArray
    a: FloatArray


def line_frame(direction: ArrayLike) -> FloatArray:
    """Axes of a line of unit `direction` as rows, shape (3, 3): the direction d, then two
    across it, u (horizontal: d x z normalised, or x when d is vertical) and w = d x u."""
    d = np.asarray(direction, dtype=float)
    u = np.cross(d, (0.0, 0.0, 1.0))
    u = u / np.linalg.norm(u) if np.linalg.norm(u) > 1e-12 else np.array([1.0, 0.0, 0.0])
    return np.array([d, u, np.cross(d, u)])


@dataclass(frozen=True)
class CartesianLine:
    """p(t) = p0 + s(t) d / |d| over [0, duration].

    Attributes:
        start: p0, the frame's origin at the start configuration [m], shape (3,).
        move: d, the displacement [m], shape (3,), nonzero.
        duration: T [s].
        profile: s(t).
    """

    start: FloatArray
    move: FloatArray
    duration: float
    profile: Profile

    @property
    def length(self) -> float:
        """L = |d| [m]."""
        return float(np.linalg.norm(self.move))

    @property
    def direction(self) -> FloatArray:
        """d / L, shape (3,)."""
        return np.asarray(self.move, dtype=float) / self.length

    @property
    def frame(self) -> FloatArray:
        """The line's axes as rows (:func:`line_frame`), shape (3, 3)."""
        return line_frame(self.direction)

    @property
    def switch_times(self) -> tuple[float, ...]:
        return self.profile.switch_times(self.duration)

    @property
    def position_scale(self) -> float:
        """The largest coordinate along the line [m]: the scale of its round-off."""
        return float(max(np.abs(self.start).max(), np.abs(self.start + self.move).max()))

    def sample(self, t: ArrayLike, side: ArrayLike = 1) -> LineSamples:
        """The commanded motion at times `t` [s]; `side` picks a switch time's side
        (-1 before, +1 after; see :mod:`validate.task.path`)."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        sides = np.broadcast_to(np.asarray(side, dtype=float), times.shape)
        s, sd, sdd = self.profile.evaluate(times, sides, length=self.length, duration=self.duration)
        d = self.direction
        return LineSamples(
            t=times,
            p=self.start + s[:, None] * d,
            v=sd[:, None] * d,
            a=sdd[:, None] * d,
        )
