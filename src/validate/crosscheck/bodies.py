"""Localization: which body, which quantity, both values, when a rigid-body gap remains.

Both libraries' per-joint bodies (:mod:`validate.engines.inertial`: welded bodies
merged, world frame at q = 0) are compared quantity by quantity: mass, centre of mass,
rotational inertia about it, the joint's anchor and axis. A difference is listed when it
exceeds the run's relative tolerance of that quantity's own scale (the body's mass and
inertia, the robot's size for positions, 1 for a unit axis), largest first, with the
likely cause where one is known.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.engines.inertial import JointBody, ParserGaps


@dataclass(frozen=True)
class Difference:
    """One quantity of one body that the two libraries read differently.

    Attributes:
        joint: The joint that moves the body.
        body: The body's name(s) as MuJoCo has them.
        pinocchio_body: Pinocchio's names of the bodies on that joint (its fixed links
            included), when they differ from MuJoCo's; else "".
        quantity: "mass", "centre of mass", "rotational inertia", "joint anchor" or
            "joint axis".
        unit: Of the two values.
        mujoco: MuJoCo's value (a number or a list), world frame at q = 0.
        pinocchio: Pinocchio's value.
        relative: |difference| over the quantity's scale (see the module).
        cause: The likely cause, or "".
        reading: Which library read the file as it states and which misread it, when a
            third reading tells (:mod:`.reading`), or "".
        confirmed: The third reading confirms the cause (said "because", not "likely").
    """

    joint: str
    body: str
    pinocchio_body: str
    quantity: str
    unit: str
    mujoco: float | list[float] | list[list[float]]
    pinocchio: float | list[float] | list[list[float]]
    relative: float
    cause: str
    reading: str = ""
    confirmed: bool = False

    def line(self) -> str:
        """One line: the body, the quantity, both values, how far apart, the cause."""
        unit = f" {self.unit}" if self.unit else ""
        text = (
            f"{self._where()}: {self.quantity} MuJoCo {_fmt(self.mujoco)}, Pinocchio "
            f"{_fmt(self.pinocchio)}{unit} ({self.relative:.2g} apart, relative)"
        )
        text += f"; {self.reading}" if self.reading else ""
        return f"{text}; {self._why()}" if self.cause else text

    def short(self) -> str:
        """The line without the values (but for the reading's): for the verdict."""
        text = f"{self._where()}: {self.quantity} {self.relative:.2g} apart (relative)"
        text += f"; {self.reading}" if self.reading else ""
        return f"{text}, {self._why()}" if self.cause else text

    def _why(self) -> str:
        return f"{'because' if self.confirmed else 'likely'} {self.cause}"

    def _where(self) -> str:
        also = f"; Pinocchio's bodies {self.pinocchio_body}" if self.pinocchio_body else ""
        return f"body {self.body!r} (joint {self.joint}{also})"


def _fmt(x: float | list[float] | list[list[float]]) -> str:
    return str(np.array2string(np.asarray(x), precision=6, separator=", ")).replace("\n", "")


def compare(
    mujoco: dict[str, JointBody],
    pinocchio: dict[str, JointBody],
    *,
    rtol: float,
    mjcf: bool,
    gaps: ParserGaps | None = None,
    free: frozenset[str] = frozenset(),
) -> tuple[Difference, ...]:
    """Every quantity the libraries read differently by more than `rtol`, largest first.

    Args:
        mujoco, pinocchio: Joint name -> body, from each library (the same names).
        rtol: Relative tolerance per quantity (the run's rtol, at least 1e-12: round-off).
        mjcf: Whether Pinocchio read an MJCF file (its parser's known gaps apply).
        gaps: What the MJCF file Pinocchio read sets that its parser ignores: the likely
            cause of a mass, centre of mass or inertia that differs, before any other.
        free: The free joints: no axis to compare (six dofs).
    """
    rtol = max(rtol, 1e-12)
    everything = [*mujoco.values(), *pinocchio.values()]
    length = max([1e-300, *(float(np.abs(np.r_[b.com, b.anchor]).max()) for b in everything)])
    found = []
    for name, a in mujoco.items():
        b = pinocchio[name]
        body = ", ".join(a.bodies) or "?"
        pin_body = ", ".join(b.bodies)
        pin_body = "" if pin_body == body else pin_body
        # (quantity, unit, MuJoCo's, Pinocchio's, scale, likely cause)
        scaled, defaulted = file_causes(a, gaps if mjcf else None)
        rows: list[tuple[str, str, Any, Any, float, str]] = [
            ("mass", "kg", a.mass, b.mass, max(a.mass, b.mass),
             scaled or defaulted or _mass_cause(a, b, mjcf))
        ]  # fmt: skip
        if a.mass > 0 and b.mass > 0:
            scale = max(float(np.abs(a.inertia).max()), float(np.abs(b.inertia).max()))
            merged = _merged_cause(a, b)
            rows += [
                ("centre of mass", "m", a.com, b.com, length,
                 defaulted or merged or "a different inertial origin"),
                ("rotational inertia", "kg*m^2", a.inertia, b.inertia, scale,
                 scaled or defaulted or _inertia_cause(a, b, scale * rtol) or merged),
            ]  # fmt: skip
        rows += [
            ("joint anchor", "m", a.anchor, b.anchor, length, "a different joint origin"),
        ]
        if name not in free:
            rows.append(("joint axis", "", a.axis, b.axis, 1.0, "a different joint axis"))
        for quantity, unit, x, y, scale, cause in rows:
            rel = float(np.abs(np.subtract(x, y)).max()) / scale if scale > 0 else 0.0
            if rel > rtol:
                values = np.asarray(x).tolist(), np.asarray(y).tolist()
                found.append(Difference(name, body, pin_body, quantity, unit, *values, rel, cause))
    return tuple(sorted(found, key=lambda d: -d.relative))


def agree(a: JointBody, b: JointBody, rtol: float) -> bool:
    """Whether two readings of one body have the same mass, centre of mass and inertia,
    each within `rtol` (at least 1e-12, round-off) of its scale: the mass, the body's
    reach (its centre of mass and anchor), its largest inertia entry."""
    rtol = max(rtol, 1e-12)
    length = max(1e-300, *(float(np.abs(np.r_[x.com, x.anchor]).max()) for x in (a, b)))
    inertia = max(1e-300, float(np.abs(a.inertia).max()), float(np.abs(b.inertia).max()))
    return bool(
        abs(a.mass - b.mass) <= rtol * max(a.mass, b.mass)
        and np.abs(a.com - b.com).max() <= rtol * length
        and np.abs(a.inertia - b.inertia).max() <= rtol * inertia
    )


def visual_cause(geoms: int) -> str:
    """The cause of a body Pinocchio's MJCF parser reads without its visual geoms."""
    return (
        f"Pinocchio's MJCF parser ignores the mass of geoms with contype = conaffinity "
        f"= 0, and these bodies have {geoms}"
    )


def file_causes(a: JointBody, gaps: ParserGaps | None) -> tuple[str, str]:
    """What the file sets and Pinocchio's MJCF parser ignores, for this body: the cause of
    scaled masses and inertias (settotalmass) and of its geoms' masses (<default>)."""
    if gaps is None:
        return "", ""
    scaled = ""
    if gaps.settotalmass is not None:
        scaled = (
            f'Pinocchio\'s MJCF parser ignores <compiler settotalmass="{gaps.settotalmass:g}">'
            f", by which MuJoCo scales every body's mass and inertia to {gaps.settotalmass:g}"
            " kg in all"
        )
    geoms = sum(gaps.default_mass_geoms.get(name, 0) for name in a.bodies)
    defaulted = ""
    if geoms:
        defaulted = (
            "Pinocchio's MJCF parser ignores a geom mass set in a <default> class (it gives "
            f"the geom density 1000 instead), and these bodies have {geoms} such geom"
            f"{'' if geoms == 1 else 's'}"
        )
    return scaled, defaulted


def _mass_cause(a: JointBody, b: JointBody, mjcf: bool) -> str:
    if mjcf and a.visual_geoms and b.mass < a.mass:
        return visual_cause(a.visual_geoms)
    if a.mass == 0.0 or b.mass == 0.0:
        keeps = "Pinocchio" if a.mass == 0.0 else "MuJoCo"
        return f"a massless body: only {keeps} gives it mass"
    return ""


def _merged_cause(a: JointBody, b: JointBody) -> str:
    """A welded link Pinocchio merged into this joint's body and MuJoCo does not have."""
    extra = [name for name in b.bodies if name not in a.bodies]
    if not extra:
        return ""
    return (
        f"a welded link merged differently: Pinocchio merges {', '.join(extra)} into this "
        "body, MuJoCo has no body of that name (it fuses welded links, and drops the "
        "inertia of a massless one, which Pinocchio keeps)"
    )


def _inertia_cause(a: JointBody, b: JointBody, atol: float) -> str:
    moments_a, moments_b = np.linalg.eigvalsh(a.inertia), np.linalg.eigvalsh(b.inertia)
    if np.abs(moments_a - moments_b).max() <= atol:
        return (
            "an inertial rotation dropped or changed (the principal moments agree, "
            "their axes do not)"
        )
    return ""


def tree_mismatch(mujoco: dict[str, JointBody], pinocchio: dict[str, JointBody]) -> str:
    """Why the two kinematic trees cannot be matched joint by joint, or "" when they can."""
    wrong = [
        f"{name} rides on {a.parent or 'the base'} in MuJoCo, on "
        f"{pinocchio[name].parent or 'the base'} in Pinocchio"
        for name, a in mujoco.items()
        if pinocchio[name].parent != a.parent
    ]
    return "; ".join(wrong)
