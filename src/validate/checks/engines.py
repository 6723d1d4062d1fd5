"""MuJoCo Warp against MuJoCo C on one task: the side by side's checks and its floor rule.

`python -m validate engines` (:mod:`validate.sidebyside`) runs both engines on the same
arm, controls and timesteps; the checks here judge what it measured: the inverse
dynamics on the plan's states, the two runs' states at the same dt, and Warp's order of
accuracy above the float32 floor that :func:`floor_index` finds in its error-vs-dt sweep.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from validate.arrays import FloatArray
from validate.checks import tolerances, verification
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.study import observed_order
from validate.checks.torques import largest_gap


def floor_index(dts: Sequence[float], errors: Sequence[float], *, order: int) -> int | None:
    """The first timestep of a sweep below which the error stops shrinking, or None.

    From a timestep h_i to the first one at least twice as fine, h_j <= h_i / 2, an error
    of order p shrinks by (h_i / h_j)^p, an error at the precision's floor not at all.
    The rule splits the two halfway on the log scale: the error stops shrinking at h_i
    when it shrinks by less than (h_i / h_j)^(p/2), i.e. the local order is below p/2.
    (:func:`validate.checks.verification.stops_shrinking`, the rule of
    :func:`validate.checks.tracking.float32_floor` too). At least a halving: over
    a smaller ratio (4 to 2.5 ms) the expected shrink is so small that the floor's noise
    alone can hide it. The rule is fixed by the order alone, before any run.

    Args:
        dts: Timesteps [s], largest first.
        errors: The max error [m] at each.
        order: The integrator's order p.

    Returns:
        The index i of h_i, or None when the error shrinks at every step of the sweep.
    """
    for i in range(len(dts)):
        j = next((k for k in range(i + 1, len(dts)) if dts[k] <= dts[i] / 2), None)
        if j is None:
            break
        if verification.stops_shrinking((dts[i], errors[i]), (dts[j], errors[j]), order=order):
            return i
    return None


def floor_value(errors: Sequence[float], index: int | None) -> float | None:
    """The floor [m]: the largest error at the timesteps finer than the floor's (None
    without one).

    The finer ones: the error at the floor's own timestep may still hold truncation. The
    largest, not the last: the noise's size, which a smaller dt may dip below once by
    luck and not again.
    """
    if index is None or index + 1 >= len(errors):
        return None
    return float(max(errors[index + 1 :]))


def inverse_agreement(c: FloatArray, warp: FloatArray, t: FloatArray, *, tol: Tolerance) -> Check:
    """Max |mjw.inverse - mj_inverse| over the plan's states and both joints.

    Args:
        c, warp: The torques [N*m], shape (n, 2). t: The states' times [s], shape (n,).
        tol: :func:`validate.checks.tolerances_float32.float32_torque_tolerance` of the
            torque scale.
    """
    value, where = largest_gap(c, warp, t)
    return make_check(
        CheckId.ENGINES_INVERSE,
        value,
        tol,
        meaning="MuJoCo Warp's inverse dynamics give MuJoCo C's torques on every state",
        detail=where,
    )


def state_difference(
    name: CheckId, diff: FloatArray, t: FloatArray, *, tol: Tolerance, what: str
) -> Check:
    """Max of a difference between the two engines' runs at the same dt.

    Args:
        name: ENGINES_THETA or ENGINES_EE.
        diff: |Warp - C| per time (and joint), shape (n,) or (n, 2), in tol's unit.
        t: Times [s], shape (n,).
        what: What is compared, e.g. "the joint angles".
    """
    d = np.asarray(diff).reshape(len(t), -1)
    k, j = np.unravel_index(int(np.argmax(np.where(np.isfinite(d), d, np.inf))), d.shape)
    where = f"joint {j + 1}, " if d.shape[1] > 1 else ""
    return make_check(
        name,
        float(d[k, j]),
        tol,
        meaning=f"MuJoCo Warp and MuJoCo C, on the same controls and dt, give {what} within "
        "float32's round-off: the same physics",
        detail=f"largest at {where}t = {t[k]:.3f} s, over {len(t)} states",
    )


# A timestep enters the order's fit when its error is more than this many times the
# floor: an error within twice the noise's size may be half noise, which bends the fit's
# slope by a share of a decade, as much as ORDER accepts.
FIT_ABOVE_FLOOR = 2.0


def order_above_floor(
    dts: Sequence[float],
    errors: Sequence[float],
    *,
    expected: int,
    index: int | None,
    floor: float | None,
) -> tuple[Check, float]:
    """Warp's observed order over the sweep's timesteps coarser than its float32 floor
    whose errors are more than FIT_ABOVE_FLOOR times the floor.

    Args:
        dts: Timesteps [s], largest first. errors: Warp's max error [m] at each.
        expected: The integrator's order.
        index: :func:`floor_index` of the sweep (None: every timestep is fitted).
        floor: :func:`floor_value` of the sweep [m], or None.

    Returns:
        The check (|observed - expected| within tolerances.ORDER) and the observed order.
    """
    use = tuple(index is None or i < index for i in range(len(dts)))
    above = 0.0 if floor is None else FIT_ABOVE_FLOOR * floor
    order, fitted, _ = observed_order(tuple(dts), tuple(errors), floor=above, use=use)
    kept = [f"{1e3 * h:g}" for h, f in zip(dts, fitted, strict=True) if f]
    detail = f"fitted over dt = {', '.join(kept)} ms" if kept else "no timestep to fit"
    if index is not None:
        detail += (
            f" (coarser than dt = {1e3 * dts[index]:g} ms, where Warp's error stops shrinking, "
            f"and above {FIT_ABOVE_FLOOR:g} x its float32 floor {floor:.3g} m)"
        )
    if not math.isfinite(order):
        detail += "; too few timesteps above the floor to fit an order"
    check = make_check(
        CheckId.ENGINES_ORDER,
        abs(order - expected),
        tolerances.ORDER,
        meaning=f"MuJoCo Warp's error shrinks as dt^{expected} above its float32 floor, as "
        "the integrator's does: the same discretization",
        detail=detail,
    )
    return check, order
