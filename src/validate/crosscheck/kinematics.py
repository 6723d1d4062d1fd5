"""`--against`: are the two files the same robot, not only the same torques?

Joint torques cannot see everything: a joint moved along its parent's axis moves no
torque about that axis. So the two robots are compared themselves, each quantity within
its written-precision bound (:mod:`validate.checks.tolerances_kinematics`, fixed from the
robots' sizes before the comparison): every joint's anchor and axis and every body frame
both files name, in the world frame at q = 0 and at CONFIGURATIONS seeded random
configurations; every body's mass, centre of mass and rotational inertia (q = 0); the
joint limits both files state.

A fault upstream moves everything below it, so the cause is the most upstream quantity
above its bound: the shallowest joint first, and on one joint its origin, its axis, its
body's frame, then the body's inertia and the joint's limits.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.tolerances_kinematics import KinematicBounds, kinematic_bounds
from validate.engines import frames
from validate.engines.inertial import JointBody

CONFIGURATIONS = 8  # besides q = 0
SEED = 0
# On one joint, what moves what: the origin and axis place the body, its frame carries the
# inertia; the limits move nothing.
_ORDER = ("origin", "axis", "frame origin", "frame rotation", "mass", "centre of mass",
          "rotational inertia", "limits")  # fmt: skip


@dataclass(frozen=True)
class Mismatch:
    """One compared quantity: how far apart the two files put it, and its bound.

    Attributes:
        subject: "joint NAME" or "body 'NAME'".
        joint: The joint that moves it ("" for a body welded to the world).
        depth: How many joints from the world that joint is (0 for the world).
        quantity: One of _ORDER.
        unit: Of value and bound ("relative" for mass, inertia and limits).
        value: How far apart: a distance, an angle, or a relative difference.
        bound: Its written-precision bound.
        configuration: The configuration where it is largest (0: q = 0; -1: limits,
            the same in every configuration).
        mujoco, pinocchio: The two values there.
    """

    subject: str
    joint: str
    depth: int
    quantity: str
    unit: str
    value: float
    bound: float
    configuration: int
    mujoco: list[float] | float
    pinocchio: list[float] | float

    @property
    def over(self) -> bool:
        return not self.value <= self.bound

    def short(self) -> str:
        """E.g. "joint elbow's origin is 1 mm apart (bound 0.139 mm, at q = 0)"."""
        verb = "are" if self.quantity == "limits" else "is"
        where = {0: ", at q = 0", -1: ""}.get(self.configuration, f", configuration "
                                              f"{self.configuration}")  # fmt: skip
        return (
            f"{self.subject}'s {self.quantity} {verb} {_amount(self.value, self.unit)} apart"
            f" (bound {_amount(self.bound, self.unit)}{where})"
        )


def _amount(x: float, unit: str) -> str:
    if unit == "m":
        return f"{1e3 * x:.3g} mm"
    return f"{x:.3g} of its size" if unit == "relative" else f"{x:.3g} {unit}"


@dataclass(frozen=True)
class Kinematics:
    """The two robots compared.

    Attributes:
        configurations: q per joint name of each configuration compared (the first q = 0).
        reach: The robot's reach [m] (the larger of the two files').
        depth: Placements in its longest chain (the larger of the two).
        bounds: Each quantity's bound.
        compared: How many quantities were compared.
        mismatches: Those above their bound, the most upstream first.
        closest: The quantity nearest its bound (value over bound largest).
    """

    configurations: tuple[dict[str, float], ...]
    reach: float
    depth: int
    bounds: KinematicBounds
    compared: int
    mismatches: tuple[Mismatch, ...]
    closest: Mismatch | None

    @property
    def agree(self) -> bool:
        return not self.mismatches


def compare(
    mj_model: Any,
    pin_model: Any,
    mj_bodies: dict[str, JointBody],
    pin_bodies: dict[str, JointBody],
    ranges: Mapping[str, tuple[float, float]],
    *,
    free: frozenset[str] = frozenset(),
) -> Kinematics:
    """Compares MuJoCo's robot with Pinocchio's (see the module).

    Args:
        mj_model, pin_model: The two libraries' models.
        mj_bodies, pin_bodies: Their per-joint bodies at q = 0 (engines.inertial).
        ranges: Joint name -> the range its configurations are drawn from (a free
            joint's: its x position, the rest of its pose at the identity).
        free: The free joints: no axis to compare (six dofs).
    """
    rng = np.random.default_rng(SEED)
    names = list(ranges)
    configurations = [dict.fromkeys(names, 0.0)]
    for _ in range(CONFIGURATIONS):
        configurations.append({n: float(rng.uniform(*ranges[n])) for n in names})
    q_max = max([0.0, *(abs(q) for c in configurations for q in c.values())])
    size_mj, size_pin = frames.mujoco_size(mj_model), frames.pinocchio_size(pin_model)
    reach, depth = max(size_mj.reach, size_pin.reach), max(size_mj.depth, size_pin.depth)
    bounds = kinematic_bounds(reach, depth, q_max)
    joint_depth = {n: _depth(n, mj_bodies) for n in mj_bodies}
    owner = {b: n for n, body in mj_bodies.items() for b in body.bodies}
    rows: dict[tuple[str, str], Mismatch] = {}

    def add(subject: str, joint: str, quantity: str, tol: Tolerance, value: float,
            k: int, a: Any, b: Any) -> None:  # fmt: skip
        key = (subject, quantity)
        if key in rows and rows[key].value >= value:
            return
        values = np.asarray(a).tolist(), np.asarray(b).tolist()
        rows[key] = Mismatch(subject, joint, joint_depth.get(joint, 0), quantity, tol.unit,
                             float(value), tol.value, k, *values)  # fmt: skip

    for k, q in enumerate(configurations):
        fa, fb = frames.mujoco_frames(mj_model, q), frames.pinocchio_frames(pin_model, q)
        for n in names:
            a, b = fa.anchors[n], fb.anchors[n]
            add(f"joint {n}", n, "origin", bounds.length, _distance(a, b), k, a, b)
            if n not in free:
                a, b = fa.axes[n], fb.axes[n]
                add(f"joint {n}", n, "axis", bounds.angle, _angle(a, b), k, a, b)
        for body in sorted(set(fa.bodies) & set(fb.bodies)):
            (pa, ra), (pb, rb) = fa.bodies[body], fb.bodies[body]
            joint = owner.get(body, "")
            add(f"body {body!r}", joint, "frame origin", bounds.length, _distance(pa, pb),
                k, pa, pb)  # fmt: skip
            turn = _rotation_angle(ra.T @ rb)
            add(f"body {body!r}", joint, "frame rotation", bounds.angle, turn, k, ra, rb)
    for n, ma in mj_bodies.items():
        jb, subject = pin_bodies[n], f"body {', '.join(ma.bodies) or '?'!r}"
        mass = max(ma.mass, jb.mass)
        add(subject, n, "mass", bounds.mass, abs(ma.mass - jb.mass) / mass if mass else 0.0,
            0, ma.mass, jb.mass)  # fmt: skip
        if ma.mass > 0 and jb.mass > 0:
            add(subject, n, "centre of mass", bounds.length, _distance(ma.com, jb.com), 0,
                ma.com, jb.com)  # fmt: skip
            scale = max(float(np.abs(ma.inertia).max()), float(np.abs(jb.inertia).max()))
            apart = float(np.abs(ma.inertia - jb.inertia).max()) / scale if scale else 0.0
            add(subject, n, "rotational inertia", bounds.inertia, apart, 0, ma.inertia, jb.inertia)
    lim_mj, lim_pin = frames.mujoco_limits(mj_model), frames.pinocchio_limits(pin_model)
    for n in sorted(set(lim_mj) & set(lim_pin)):
        la, lb = np.asarray(lim_mj[n]), np.asarray(lim_pin[n])
        scale = float(max(np.abs(la).max(), np.abs(lb).max()))
        apart = float(np.abs(la - lb).max()) / scale if scale else 0.0
        add(f"joint {n}", n, "limits", bounds.limit, apart, -1, la, lb)
    found = list(rows.values())
    upstream = lambda m: (m.depth, _ORDER.index(m.quantity), -m.value / m.bound)  # noqa: E731
    over = sorted((m for m in found if m.over), key=upstream)
    closest = max(found, key=lambda m: m.value / m.bound if m.bound else np.inf, default=None)
    return Kinematics(
        configurations=tuple(configurations), reach=reach, depth=depth, bounds=bounds,
        compared=len(found), mismatches=tuple(over), closest=closest,
    )  # fmt: skip


def _depth(joint: str, bodies: dict[str, JointBody]) -> int:
    depth = 0
    while joint:
        depth, joint = depth + 1, bodies[joint].parent
    return depth


def _distance(a: Any, b: Any) -> float:
    return float(np.linalg.norm(np.subtract(a, b)))


def _angle(a: Any, b: Any) -> float:
    """The angle between two unit vectors, accurate when small (atan2 of |a x b|, a . b)."""
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)))


def _rotation_angle(r: np.ndarray) -> float:
    """The angle of a rotation matrix, accurate when small (from its skew part)."""
    skew = 0.5 * np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return float(np.arctan2(skew, 0.5 * (np.trace(r) - 1.0)))


def check(k: Kinematics) -> Check:
    """The check: the most upstream quantity above its bound, else the one nearest it."""
    item = k.mismatches[0] if k.mismatches else k.closest
    if item is None:
        tol = Tolerance(0.0, "m", "nothing to compare")
        return make_check(CheckId.CROSSCHECK_KINEMATICS, 0.0, tol, meaning="", detail="")
    tol = Tolerance(item.bound, item.unit, getattr(k.bounds, _BOUND[item.quantity]).reason)
    if k.mismatches:
        more = len(k.mismatches) - 1
        detail = f"{item.short()}; the most upstream of {len(k.mismatches)} above their bound"
        detail += f" ({more} below it or on it follow from it or add to it)" if more else ""
    else:
        detail = f"all {k.compared} quantities within their bounds; nearest: {item.short()}"
    return make_check(
        CheckId.CROSSCHECK_KINEMATICS,
        item.value,
        tol,
        meaning="the two files place every joint (origin, axis), body frame and body "
        f"inertia, and limit every joint, alike: at q = 0 and {CONFIGURATIONS} seeded "
        "configurations, each within its written-precision bound",
        detail=detail,
    )


_BOUND = {"origin": "length", "axis": "angle", "frame origin": "length",
          "frame rotation": "angle", "mass": "mass", "centre of mass": "length",
          "rotational inertia": "inertia", "limits": "limit"}  # fmt: skip
