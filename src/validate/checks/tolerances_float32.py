"""MuJoCo Warp's tolerances: float64's bounds (:mod:`validate.checks.tolerances`) with
float32's unit round-off 2^-24 in place of float64's, and the floors float32 sets.

Every bound here is derived from the precision, the operation counts and margins of the
float64 bounds, and the problem's own scales, before any Warp run.
"""

from __future__ import annotations

import math

from validate.checks.check import Tolerance
from validate.checks.tolerances import (
    DYNAMICS_OPERATIONS,
    ROUNDOFF_STEPS_FACTOR,
    TORQUE_ATOL,
    energy_bound,
)

# MuJoCo Warp computes in float32: unit round-off 2^-24 (about 6e-8), where MuJoCo C's
# float64 has eps/2. The float32 bounds below are float64's with this unit in place of
# EPS, the same operation counts and margins: derived from the precision and the
# problem's scales alone, before any Warp run.
FLOAT32_UNIT_ROUNDOFF = 2.0**-24


def float32_torque_tolerance(scale: float) -> Tolerance:
    """The bound [N*m] on MuJoCo Warp's `mjw.inverse` against a float64 torque.

    Args:
        scale: The largest torque or torque part [N*m].
    """
    u = FLOAT32_UNIT_ROUNDOFF
    rel = ROUNDOFF_STEPS_FACTOR * DYNAMICS_OPERATIONS * u * scale
    return Tolerance(
        TORQUE_ATOL + rel,
        "N*m",
        f"{TORQUE_ATOL:g} N*m + {ROUNDOFF_STEPS_FACTOR:g} x {DYNAMICS_OPERATIONS} operations x "
        f"float32's unit round-off 2^-24 x the largest torque or torque part {scale:.4g} N*m "
        f"= {TORQUE_ATOL + rel:.3g} N*m: MuJoCo Warp holds the states, the model and its "
        "sums in float32 (the float64 bound with float32's unit); an effect one computation "
        "has and another lacks moves the torques by more",
    )


def float32_state_floor(scale: float, steps: int) -> float:
    """What float32 round-off of the state leaves in a position of size `scale` after
    `steps` steps, in the unit of `scale`.

    Each step rounds the state to float32 (relative error up to 2^-24); independent
    roundings add up like a random walk, so after N steps about sqrt(N) u X (the
    probabilistic form of Higham's bound, which the worst case N u X overstates by
    orders of magnitude for N in the thousands). Differences between runs below it are
    float32 noise, not truncation.
    """
    return math.sqrt(steps) * FLOAT32_UNIT_ROUNDOFF * scale


def open_loop_growth(duration: float, length: float, g: float) -> float:
    """How much a small state perturbation may grow open loop over the move, exp(sqrt(g/l) T).

    An arm of reach l under gravity g has no mode faster than an inverted pendulum of
    that length, whose perturbations grow as exp(sqrt(g / l) t); sqrt(g / l) T is the
    dimensionless measure :func:`validate.checks.convergence.time_unit` reasons with
    (2.21 for Example 3A: a growth of 9.1).

    Args:
        duration: The move's duration T [s].
        length: The arm's reach l1 + l2 [m].
        g: Gravity [m/s^2].
    """
    return math.exp(math.sqrt(g / length) * duration)


def float32_state_difference(scale: float, steps: int, growth: float) -> float:
    """The bound on a float32 run's state against the float64 run of the same map, in the
    unit of `scale`.

    Both engines step the same discrete map (the same integrator, dt and held controls),
    so the float64 run's truncation error is the float32 run's too and cancels in their
    difference; what remains is float32's. Each step rounds the angles to float32, an
    error of at most u = 2^-24 of max |theta|, and the rates, at most u max |omega|,
    which the rest of the move integrates into the angles, at most u T max |omega|: per
    step at most u X with X = max |theta| + T max |omega|. Over N steps the worst case
    adds them, N u X (Higham's deterministic bound, not the random walk sqrt(N) u X: with
    a small dt the increments are nearly alike from step to step and so are their
    roundings, which then add; measured on a slow 0.2 s move at dt = 0.1 ms, 1.2e-5 rad
    against the random walk's 6e-6). The arithmetic of a step's increment errs by k u of
    the increment, about X / N, N k u X / N = k u X in all, under the rounding's for
    N > k (k ~ DYNAMICS_OPERATIONS / 10 per state variable). A perturbation made at any
    time grows open loop by at most `growth` (:func:`open_loop_growth`) by the end, so
    bound = growth N u X. Each factor is dimensionless or X's: the same share of the
    state's scale at every mass and length scale.

    Args:
        scale: The coordinate's scale X [rad] (max |theta| + T max |omega|).
        steps: The run's steps N.
        growth: The open-loop growth of a perturbation over the move.
    """
    return growth * steps * FLOAT32_UNIT_ROUNDOFF * scale


def float32_engines_tolerance(bound: float, unit: str, what: str) -> Tolerance:
    """A :func:`float32_state_difference` bound as the tolerance of the side-by-side check.

    Args:
        bound: The bound, in `unit`.
        unit: "rad" or "m".
        what: The factors it is made of, for the reason.
    """
    return Tolerance(
        bound,
        unit,
        f"{what}: float32's rounding of the state each step (2^-24 of its scale), added up "
        "over the steps (the worst case), grown open loop by at most exp(sqrt(g/l) T) (an "
        "inverted pendulum of the arm's reach); the float64 run's truncation is the same "
        "map's and cancels, so a different model moves the runs apart by more (on Example "
        "3A at dt = 1 ms, a point mass 6e-4 of itself off)",
    )


# A float32 run's error enters an order fit only this many times above its state floor
# (float32_state_floor, a typical size, not a bound): it is then at most 1/5 round-off,
# which moves its point by log10(1.2) = 0.08 decade; the fewest points a fit takes span
# at least 0.7 decade of dt (MIN_FIT_POINTS neighbouring shares of the study, 1/40 to
# 1/200 of the time unit), so one such point bends the slope by at most about 0.11, within
# the ORDER tolerance. float64's study floor has 10 for the same reason, on a fourth order
# whose errors fall 16-fold a halving.
FLOAT32_FIT_MARGIN = 5.0


def float32_fit_floor(scale: float, steps: int) -> float:
    """The error [m, the unit of `scale`] at or below which a float32 run of `steps` steps
    is float32's round-off, not its integrator's, in an order fit:
    FLOAT32_FIT_MARGIN sqrt(N) u X (6.3e-6 m for Example 3A at 5 ms, 2.8e-5 m at 0.25 ms).
    """
    return FLOAT32_FIT_MARGIN * float32_state_floor(scale, steps)


def float32_verification_floor(scale: float, steps: int) -> float:
    """The round-off floor [unit of `scale`] of a float32 solution verification whose
    reruns reach float32's floor: ROUNDOFF_STEPS_FACTOR sqrt(N) u X, N the finest rerun's
    steps. A difference of two runs within 10 floors may carry 10 % round-off, which moves
    the order observed over one halving by log2(1.1) = 0.14, the whole ORDER tolerance (as
    float64's roundoff_floor keeps 10 times its N eps X)."""
    return ROUNDOFF_STEPS_FACTOR * float32_state_floor(scale, steps)


def float32_energy_tolerance(scale: float, steps: int, energy_scale: float = 0.0) -> Tolerance:
    """The energy-balance bound [J] of a MuJoCo Warp run of `steps` steps exchanging up to
    `scale` J: float64's :func:`validate.checks.tolerances.energy_tolerance` with float32's
    round-off floor in place of float64's.

    Each step rounds the state to float32 (u = 2^-24), which moves the energy without
    work by u |theta| |dE/dtheta| + u |omega| |dE/domega|; the roundings add up like a
    random walk (as :func:`float32_state_floor`), and the floor keeps
    ROUNDOFF_STEPS_FACTOR of it, as float64's keeps 10 N eps max|W|
    (:func:`float32_verification_floor`). The scale is max |W|, the scale the energy's
    solution verification floors with too, or the energies' own size where it is the
    larger (as float64's): E(t) - E(0) is a difference of terms that large, each rounded
    to float32 (a short move of an arm exchanges little work against its potential). Dimensionless
    but for the scale: the same share at every mass and length scale.

    Args:
        scale: The largest work exchanged, max |W| [J].
        steps: The run's steps N.
        energy_scale: The energies' own magnitude along the path [J] (0: max |W| alone).
    """
    floor = float32_verification_floor(max(scale, energy_scale), steps)
    return energy_bound(
        scale,
        floor,
        f"float32's round-off floor {ROUNDOFF_STEPS_FACTOR:g} sqrt(N) u max|W| = {floor:.3g} J "
        f"of N = {steps} steps (MuJoCo Warp rounds the state to float32, u = 2^-24, every "
        "step; the roundings add up like a random walk)",
    )
