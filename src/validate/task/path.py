"""The end effector's prescribed motion: a straight segment and a motion profile along it.

The arc length along the segment from A to B (length L) is s(t), from rest at s = 0 to
rest at s = L over the duration T. Three profiles:

* ``bang-bang`` (the book's Example 3A): constant acceleration +a until the switch time
  T/2, then -a, with a = 4 L / T^2:

      s(t) = a t^2 / 2                       for t <= T/2
      s(t) = L - a (T - t)^2 / 2             for t >= T/2.

* ``trapezoid`` (trapezoidal velocity): accelerate at +a for the ramp time t_a, cruise at
  v = L / (T - t_a), decelerate at -a over the last t_a, with a = v / t_a:

      s(t) = a t^2 / 2                       for t <= t_a
      s(t) = a t_a^2 / 2 + v (t - t_a)       for t_a <= t <= T - t_a
      s(t) = L - a (T - t)^2 / 2             for t >= T - t_a.

* ``quintic`` (minimum jerk): with tau = t / T,

      s(t) = L (10 tau^3 - 15 tau^4 + 6 tau^5),

  at rest with zero acceleration at both ends; smooth, so it has no switch times. Its
  peak acceleration is (10 / sqrt(3)) L / T^2 at tau = 1/2 -+ sqrt(3)/6.

Position and velocity are continuous; the acceleration of the first two jumps at their
switch times. Where a sample falls exactly on a jump, `side` picks the one-sided limit:
-1 the value before it, +1 the value after it. Integrators whose stages land on a switch
need this to keep their order of accuracy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from validate.arrays import FloatArray

# Bisection halves the bracket [0, T] each step: 64 steps reach the float64 spacing of T.
_BISECTION_STEPS = 64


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
class Profile:
    """A rest-to-rest motion profile s(t) along a segment.

    Attributes:
        kind: "bang-bang", "trapezoid" or "quintic".
        accel_time: Ramp time t_a of the trapezoid in [s], 0 < t_a < T/2; None otherwise.
    """

    kind: str
    accel_time: float | None = None

    def switch_times(self, duration: float) -> tuple[float, ...]:
        """Times in [s] inside (0, T) where the acceleration is discontinuous."""
        if self.kind == "bang-bang":
            return (0.5 * duration,)
        if self.kind == "trapezoid":
            ta = self._ramp()
            return (ta, duration - ta)
        return ()

    def peak_acceleration(self, length: float, duration: float) -> float:
        """Largest |s''| over the move in [m/s^2]."""
        # T * T, not T**2: a float power raises OverflowError where a product gives inf.
        if self.kind == "bang-bang":
            return 4.0 * length / (duration * duration)
        if self.kind == "trapezoid":
            ta = self._ramp()
            return length / (ta * (duration - ta))
        return 10.0 / math.sqrt(3.0) * length / (duration * duration)

    def evaluate(
        self, t: FloatArray, side: FloatArray, *, length: float, duration: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Arc length s [m], speed s' [m/s] and acceleration s'' [m/s^2], each shape (n,)."""
        T, L = duration, length
        if self.kind == "quintic":
            tau = t / T
            s = L * tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
            sd = L / T * 30.0 * tau**2 * (1.0 - tau) ** 2
            sdd = L / T**2 * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
            return s, sd, sdd
        first, last = self.switch_times(T)[0], self.switch_times(T)[-1]
        a = self.peak_acceleration(L, T)
        # At a switch time, side < 0 takes the phase before it, side > 0 the one after.
        accelerating = (t < first) | ((t == first) & (side < 0))
        decelerating = (t > last) | ((t == last) & (side > 0))
        remaining = T - t
        cruise = a * first  # the speed between the ramps; the peak speed of bang-bang
        s = np.where(
            accelerating,
            0.5 * a * t**2,
            np.where(
                decelerating, L - 0.5 * a * remaining**2, 0.5 * a * first**2 + cruise * (t - first)
            ),
        )
        sd = np.where(accelerating, a * t, np.where(decelerating, a * remaining, cruise))
        sdd = np.where(accelerating, a, np.where(decelerating, -a, 0.0))
        return s, sd, sdd

    def _ramp(self) -> float:
        if self.accel_time is None:
            raise ValueError("a trapezoid profile needs accel_time")
        return self.accel_time


@dataclass(frozen=True)
class StraightLinePath:
    """A rest-to-rest move along the segment from `start` to `end`.

    Attributes:
        start: Point A in [m], shape (2,).
        end: Point B in [m], shape (2,).
        duration: Time T of the move in [s].
        profile: How the arc length s(t) runs from 0 to L.
    """

    start: FloatArray
    end: FloatArray
    duration: float
    profile: Profile

    @property
    def length(self) -> float:
        """Segment length L in [m]."""
        return float(np.linalg.norm(self.end - self.start))

    @property
    def position_scale(self) -> float:
        """The path's largest coordinate [m]: a straight line's is at one of its ends (the
        scale of its positions' round-off)."""
        return float(np.abs(np.stack([self.start, self.end])).max())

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
        """Times in [s] where the acceleration is discontinuous (inside (0, T)); () if smooth."""
        return self.profile.switch_times(self.duration)

    @property
    def acceleration(self) -> float:
        """Peak magnitude of the acceleration along the path in [m/s^2]."""
        return self.profile.peak_acceleration(self.length, self.duration)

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
        s, sd, sdd = self.profile.evaluate(t, side, length=self.length, duration=self.duration)
        u = self.direction
        return PathSamples(
            t=t,
            p=self.start + s[:, None] * u,
            v=sd[:, None] * u,
            a=sdd[:, None] * u,
        )

    def time_at_distance(self, s: float) -> float:
        """The time in [s] at which the arc length first reaches `s` in [m], by bisection.

        Every profile's s(t) is nondecreasing, so the bracket [0, T] always holds it.
        """
        if not 0.0 <= s <= self.length:
            raise ValueError(f"s = {s} m is not on the segment [0, {self.length}] m")
        lo, hi = 0.0, self.duration
        for _ in range(_BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            reached = self.profile.evaluate(
                np.array([mid]), np.array([1]), length=self.length, duration=self.duration
            )[0][0]
            if reached < s:
                lo = mid
            else:
                hi = mid
        return hi
