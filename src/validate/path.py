"""The end effector's prescribed motion: a straight segment and a bang-bang profile.

The arc length along the segment from A to B is s(t); the book's Example 3A uses
constant acceleration +a until the switch time T/2 and -a after it, from rest to rest:

    s(t) = a t^2 / 2                         for t <= T/2
    s(t) = L - a (T - t)^2 / 2               for t >= T/2,   with L = a T^2 / 4.

Position and velocity are continuous; the acceleration jumps at T/2. Where a sample
falls exactly on the jump, `side` picks the one-sided limit: -1 the value before it,
+1 the value after it. Integrators whose stages land on the switch need this to keep
their order of accuracy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from validate.arrays import FloatArray
from validate.scenario import Scenario


@dataclass(frozen=True)
class PathSamples:
    """Commanded end-effector motion at sample times.

    Attributes:
        t: Sample times in [s], shape (n,).
        p: Position in [m], shape (n, 2).
        v: Velocity in [m/s], shape (n, 2).
        a: Acceleration in [m/s^2], shape (n, 2).
    """

    t: FloatArray
    p: FloatArray
    v: FloatArray
    a: FloatArray


@dataclass(frozen=True)
class StraightLinePath:
    """A bang-bang move along the segment from `start` to `end`.

    Attributes:
        start: Point A in [m], shape (2,).
        end: Point B in [m], shape (2,).
        duration: Time T of the move in [s].
        acceleration: Magnitude a of the acceleration in [m/s^2].
    """

    start: FloatArray
    end: FloatArray
    duration: float
    acceleration: float

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> StraightLinePath:
        return cls(
            start=np.array(scenario.start, dtype=float),
            end=np.array(scenario.end, dtype=float),
            duration=scenario.duration,
            acceleration=scenario.acceleration,
        )

    @property
    def length(self) -> float:
        """Segment length L in [m]."""
        return float(np.linalg.norm(self.end - self.start))

    @property
    def direction(self) -> FloatArray:
        """Unit vector from A to B, shape (2,)."""
        return (self.end - self.start) / self.length

    @property
    def normal(self) -> FloatArray:
        """Unit vector perpendicular to the segment (direction turned +90 deg), shape (2,)."""
        u = self.direction
        return np.array([-u[1], u[0]])

    @property
    def switch_times(self) -> tuple[float, ...]:
        """Times in [s] where the acceleration is discontinuous (inside (0, T))."""
        return (0.5 * self.duration,)

    def sample(self, t: ArrayLike, side: ArrayLike = 1) -> PathSamples:
        """Evaluates position, velocity and acceleration.

        Args:
            t: Times in [s], shape (n,), each in [0, duration].
            side: -1 or +1, scalar or shape (n,): which one-sided limit to take where t
                is exactly a switch time. Elsewhere it has no effect.

        Returns:
            The samples; arrays of shape (n, 2).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        side = np.broadcast_to(np.asarray(side), t.shape)
        if t.ndim != 1:
            raise ValueError(f"t must have shape (n,), got {t.shape}")
        T, a = self.duration, self.acceleration
        ts = self.switch_times[0]
        accelerating = (t < ts) | ((t == ts) & (side < 0))
        remaining = T - t
        s = np.where(accelerating, 0.5 * a * t**2, self.length - 0.5 * a * remaining**2)
        sd = np.where(accelerating, a * t, a * remaining)
        sdd = np.where(accelerating, a, -a)
        u = self.direction
        return PathSamples(
            t=t,
            p=self.start + s[:, None] * u,
            v=sd[:, None] * u,
            a=sdd[:, None] * u,
        )
