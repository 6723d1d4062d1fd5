"""Cross-check any model: MuJoCo's `mj_inverse` against Pinocchio's RNEA, and why they differ.

On N seeded random states (q, qd, qdd) both libraries compute the joint forces that
produce qdd. They need not agree as loaded: MuJoCo's inverse dynamics includes contact
and other constraint forces and passive forces (damping, springs), which RNEA does not.
The attribution switches those effects off in MuJoCo one after another (and zeroes the
armature in both, and gives Pinocchio MuJoCo's gravity) and measures the gap after each
step: an effect *explains* the part of the gap that disappears with it. What remains
after every step is the difference in the rigid-body dynamics the two libraries read
from the file, which must be round-off.

For a planar two-hinge arm (such as example-robot-data's double pendulum) the closed
form of :mod:`validate.analytic_inertia` is a third computation, checked against RNEA
and against `mj_inverse` with constraints off (its joint terms added).
"""

from __future__ import annotations

import dataclasses
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from validate import analytic_inertia, erd
from validate.analytic_inertia import PlanarTwoLink
from validate.arrays import FloatArray
from validate.checks import Check, Tolerance, make_check
from validate.engines import mujoco_generic, pinocchio_generic
from validate.errors import ValidateError
from validate.pipeline import environment
from validate.results import Environment

# Random states: q uniform over each joint's range (or [-pi, pi] without limits),
# qd and qdd uniform in [-max, max]: speeds and accelerations a robot joint reaches.
QD_MAX = 5.0  # [rad/s]
QDD_MAX = 20.0  # [rad/s^2]
STATES = 1000
# The agreement bound is ATOL + RTOL * max|tau|. Round-off through two recursive
# algorithms is ~1e-15 of the torques (measured: 3e-16 N*m on the double pendulum,
# 6e-14 relative on the book's arm); 1e-9 relative leaves five orders of margin, and a
# 1e-6 relative error in any mass, length or inertia exceeds it. ATOL is a floor for
# models whose torques nearly vanish.
ATOL = 1e-9  # [N*m]
RTOL = 1e-9

# (effect, what it is, how it is switched off), in the order they are switched off.
STEPS = (
    ("contacts", "contacts between geoms", "mjDSBL_CONTACT in MuJoCo; RNEA has no contacts"),
    (
        "constraints",
        "joint limits, friction loss and equality constraints",
        "mjDSBL_LIMIT, FRICTIONLOSS and EQUALITY in MuJoCo; RNEA has no constraints",
    ),
    ("damping", "joint damping", "mjDSBL_DAMPER in MuJoCo; RNEA ignores damping"),
    (
        "springs",
        "joint springs, gravity compensation and fluid forces",
        "mjDSBL_SPRING in MuJoCo (with DAMPER: no passive force at all); RNEA has none",
    ),
    ("armature", "rotor inertia (armature)", "zeroed in both libraries"),
    ("gravity", "gravity", "Pinocchio given MuJoCo's gravity vector"),
)
EFFECTS = tuple(effect for effect, _, _ in STEPS)


@dataclass(frozen=True)
class Gap:
    """|tau_MuJoCo - tau_RNEA| over the states, per state the largest over joints [N*m]."""

    max: float
    p50: float
    p90: float
    p99: float
    worst_joint: str
    worst_state: int

    @classmethod
    def of(cls, diff: FloatArray, names: tuple[str, ...]) -> Gap:
        per_state = np.abs(diff).max(axis=1)
        k = int(np.argmax(per_state))
        p50, p90, p99 = (float(x) for x in np.percentile(per_state, [50, 90, 99]))
        return cls(
            max=float(per_state[k]),
            p50=p50,
            p90=p90,
            p99=p99,
            worst_joint=names[int(np.argmax(np.abs(diff[k])))],
            worst_state=k,
        )


@dataclass(frozen=True)
class Step:
    """One effect of the attribution.

    Attributes:
        effect: Key, e.g. "damping".
        what: What the effect is.
        how: How it is switched off.
        model_has: What the model has of it (e.g. damping per joint).
        torque: Largest change of MuJoCo's (or both) torques when it alone is off [N*m].
        alone: The gap with only this effect off.
        after: The gap with this and every earlier effect off.
        explains: Whether switching it off removed more than the bound of the gap.
    """

    effect: str
    what: str
    how: str
    model_has: str
    torque: float
    alone: Gap
    after: Gap
    explains: bool


@dataclass(frozen=True)
class ClosedForm:
    """The third computation, for a planar two-hinge arm (else `reason` says why not)."""

    reason: str
    arm: PlanarTwoLink | None = None
    vs_rnea: float = float("nan")
    vs_mujoco: float = float("nan")


@dataclass(frozen=True)
class Crosscheck:
    """Everything the cross-check found; `checks` decide `passed`."""

    model_path: str
    model_format: str
    joints: tuple[str, ...]
    n_states: int
    seed: int
    qd_max: float
    qdd_max: float
    gravity_mujoco: tuple[float, float, float]
    gravity_pinocchio: tuple[float, float, float]
    torque_scale: float
    bound: float
    plain: Gap
    steps: tuple[Step, ...]
    remaining: Gap
    allow: tuple[str, ...] | None
    allowed_gap: Gap | None
    closed_form: ClosedForm
    checks: tuple[Check, ...]
    notes: tuple[str, ...]
    environment: Environment

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def explained_by(self) -> tuple[str, ...]:
        return tuple(s.effect for s in self.steps if s.explains)

    def verdict(self) -> str:
        """One line: whether the libraries agree, which effects explain the gap, what remains."""
        agree = self.plain.max <= self.bound
        head = (
            f"mj_inverse and RNEA agree as loaded (max gap {self.plain.max:.3g} N*m)"
            if agree
            else f"mj_inverse and RNEA differ by up to {self.plain.max:.3g} N*m as loaded"
        )
        if not agree:
            causes = ", ".join(self.explained_by) or "no switched effect"
            head += f"; explained by: {causes}"
        head += f"; {self.remaining.max:.3g} N*m remains (bound {self.bound:.3g} N*m)"
        if self.remaining.max > self.bound:
            head += (
                ", unexplained: the libraries read different masses, centres of mass, "
                "inertias or joint placements from the file"
            )
        failed = [c.name for c in self.checks if not c.passed]
        return ("FAIL: " + ", ".join(failed) + "; " if failed else "PASS: ") + head

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: every field, `passed`, `explained_by` and the verdict line."""
        doc = {k: _plain(getattr(self, k)) for k in self.__dataclass_fields__}
        doc.update(passed=self.passed, explained_by=list(self.explained_by), verdict=self.verdict())
        return doc

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n"


def _plain(x: Any) -> Any:
    """JSON-ready: dataclasses as dicts, tuples as lists, non-finite numbers as null."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: _plain(getattr(x, f.name)) for f in dataclasses.fields(x)}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def model_format(path: Path) -> str:
    """ "urdf" or "mjcf", from the file's root element.

    Raises:
        ValidateError: a missing file, or XML whose root is neither <robot> nor <mujoco>.
    """
    if not path.is_file():
        raise ValidateError(f"model file {path} does not exist; give an MJCF or URDF file")
    try:
        root = next(ET.iterparse(path, events=("start",)))[1].tag
    except (ET.ParseError, StopIteration, OSError) as exc:
        raise ValidateError(f"model file {path} is not readable XML: {exc}") from None
    formats = {"robot": "urdf", "mujoco": "mjcf"}
    if root not in formats:
        raise ValidateError(
            f"model file {path} has root element <{root}>; expected <robot> (URDF) or "
            "<mujoco> (MJCF)"
        )
    return formats[root]


def _sample_range(joint: mujoco_generic.Joint) -> tuple[float, float]:
    """Where to draw a joint's q: its limits when it has them, else [-pi, pi].

    A hinge's dynamics repeat every 2 pi, so a hinge range wider than a turn (URDFs write
    +-1e308 for "continuous") is sampled over one turn; unbounded numbers would overflow.
    """
    lo, hi = joint.range
    if not joint.limited or not hi > lo:
        return (-np.pi, np.pi)
    if joint.kind == "hinge" and hi - lo > 2 * np.pi:
        return (-np.pi, np.pi)
    if not (np.isfinite(lo) and np.isfinite(hi) and hi - lo < 1e6):
        raise ValidateError(
            f"joint {joint.name!r} has the range [{lo:g}, {hi:g}], too wide to sample; "
            "give it real limits"
        )
    return (float(lo), float(hi))


def sample_states(
    ranges: list[tuple[float, float]], *, n: int, seed: int, qd_max: float, qdd_max: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Seeded uniform states: q in each range, qd in [-qd_max, qd_max], qdd likewise.

    Returns:
        q, qd, qdd, each shape (n, len(ranges)).
    """
    rng = np.random.default_rng(seed)
    lo, hi = np.array(ranges, dtype=float).T
    q = rng.uniform(lo, hi, size=(n, len(ranges)))
    qd = rng.uniform(-qd_max, qd_max, size=(n, len(ranges)))
    qdd = rng.uniform(-qdd_max, qdd_max, size=(n, len(ranges)))
    return q, qd, qdd


def run(
    path: Path,
    *,
    n: int = STATES,
    seed: int = 0,
    qd_max: float = QD_MAX,
    qdd_max: float = QDD_MAX,
    atol: float = ATOL,
    rtol: float = RTOL,
    allow: tuple[str, ...] | None = None,
    package_dirs: tuple[Path, ...] = (),
) -> Crosscheck:
    """Cross-checks the model at `path` (MJCF or URDF) on `n` seeded random states.

    Args:
        path: The model file.
        n: Number of random states.
        seed: Seed of numpy's default_rng.
        qd_max: Bound of the joint velocities [rad/s].
        qdd_max: Bound of the joint accelerations [rad/s^2].
        atol: Absolute part of the agreement bound [N*m].
        rtol: Relative part, times the largest RNEA torque.
        allow: None: judge only the rigid-body dynamics left after the attribution. A
            tuple of effect names (from EFFECTS; () for none): also require agreement
            with only those switched off, e.g. () for "as loaded".
        package_dirs: Folders holding the ROS packages a URDF's package:// paths name.

    Raises:
        ValidateError: unreadable model, joints the libraries do not share by name,
            or bad options.
    """
    if n < 1 or not (qd_max >= 0 and qdd_max >= 0 and atol >= 0 and rtol >= 0):
        raise ValidateError("states must be >= 1 and the bounds and tolerances >= 0")
    unknown = sorted(set(allow or ()) - set(EFFECTS))
    if unknown:
        raise ValidateError(f"unknown effect {unknown[0]!r}; effects are {', '.join(EFFECTS)}")
    fmt = model_format(path)
    dirs = (*package_dirs, *erd.package_dirs()) if fmt == "urdf" else package_dirs
    mj_model, load_warnings = mujoco_generic.load(path, package_dirs=dirs)
    joints = mujoco_generic.joints(mj_model)
    if not joints:
        raise ValidateError(f"model file {path} has no joints: there is no dynamics to compare")
    pin_model = pinocchio_generic.load(path, fmt=fmt)
    names = tuple(j.name for j in joints)
    _match_names(names, tuple(pinocchio_generic.layout(pin_model)), path)
    ranges = [_sample_range(j) for j in joints]
    states = sample_states(ranges, n=n, seed=seed, qd_max=qd_max, qdd_max=qdd_max)
    pair = _Pair(mj_model, pin_model, names, states)
    scale = float(np.abs(pair.rnea(())).max())
    tol = Tolerance(
        atol + rtol * scale,
        "N*m",
        f"atol {atol:g} N*m + rtol {rtol:g} x the largest RNEA torque {scale:.3g} N*m: "
        "round-off through two recursive algorithms is ~1e-15 relative; a 1e-6 relative "
        "error in a mass, length or inertia exceeds it",
    )
    steps, remaining = _attribute(pair, joints, bound=tol.value)
    closed = _closed_form(pair)
    check_list = [
        make_check(
            "crosscheck: rigid-body dynamics after attribution",
            remaining.max,
            tol,
            meaning="with contacts, constraints, passive forces and armature off and gravity "
            "aligned, mj_inverse and RNEA give the same joint forces on every state",
            detail=f"largest at {remaining.worst_joint}, state {remaining.worst_state}, over "
            f"{n} states",
        )
    ]
    allowed_gap = None if allow is None else pair.gap(tuple(allow))
    if allowed_gap is not None:
        explained = ", ".join(s.effect for s in steps if s.explains) or "no switched effect"
        check_list.insert(0, _allowed_check(allowed_gap, tuple(allow or ()), explained, tol))
    check_list += _closed_form_checks(closed, tol, n)
    g_mj, g_pin = pair.gravity_mujoco, pinocchio_generic.gravity(pin_model)
    notes = list(load_warnings) + list(pair.full.warnings)
    if fmt == "mjcf" and g_mj != g_pin:
        notes.append(
            "Pinocchio's MJCF parser does not read <option gravity>: its model keeps "
            f"{g_pin}; copy MuJoCo's {g_mj} into model.gravity.linear"
        )
    return Crosscheck(
        model_path=str(path),
        model_format=fmt,
        joints=names,
        n_states=n,
        seed=seed,
        qd_max=qd_max,
        qdd_max=qdd_max,
        gravity_mujoco=g_mj,
        gravity_pinocchio=g_pin,
        torque_scale=scale,
        bound=tol.value,
        plain=pair.gap(()),
        steps=steps,
        remaining=remaining,
        allow=None if allow is None else tuple(allow),
        allowed_gap=allowed_gap,
        closed_form=closed,
        checks=tuple(check_list),
        notes=tuple(notes),
        environment=environment(path),
    )


def _match_names(mujoco_names: tuple[str, ...], pin_names: tuple[str, ...], path: Path) -> None:
    if sorted(mujoco_names) != sorted(pin_names):
        only_mj = sorted(set(mujoco_names) - set(pin_names))
        only_pin = sorted(set(pin_names) - set(mujoco_names))
        raise ValidateError(
            f"MuJoCo and Pinocchio read different joints from {path}: only in MuJoCo "
            f"{only_mj}, only in Pinocchio {only_pin} (Pinocchio's MJCF parser reads only "
            "the first top-level body); joints are matched by name"
        )


class _Pair:
    """Both libraries on the same states, with effects switched off by name.

    "armature" is zeroed in both, "gravity" means Pinocchio takes MuJoCo's gravity
    vector; every other effect is switched off in MuJoCo alone (RNEA has none of them).
    """

    def __init__(
        self, mj_model: Any, pin_model: Any, names: tuple[str, ...], states: tuple[FloatArray, ...]
    ) -> None:
        self.mj_model, self.pin_model, self.names = mj_model, pin_model, names
        self.q, self.qd, self.qdd = states
        self.gravity_mujoco = mujoco_generic.gravity(mj_model)
        self.full = mujoco_generic.inverse(mj_model, self.q, self.qd, self.qdd)

    def mujoco(self, off: tuple[str, ...]) -> FloatArray:
        off = tuple(e for e in off if e != "gravity")
        if not off:
            return self.full.tau
        return mujoco_generic.inverse(self.mj_model, self.q, self.qd, self.qdd, off=off).tau

    def rnea(self, off: tuple[str, ...]) -> FloatArray:
        return pinocchio_generic.rnea(
            self.pin_model, self.names, self.q, self.qd, self.qdd,
            zero_armature="armature" in off,
            gravity=np.array(self.gravity_mujoco) if "gravity" in off else None,
        )  # fmt: skip

    def gap(self, off: tuple[str, ...]) -> Gap:
        return Gap.of(self.mujoco(off) - self.rnea(off), self.names)


def _attribute(
    pair: _Pair, joints: tuple[mujoco_generic.Joint, ...], *, bound: float
) -> tuple[tuple[Step, ...], Gap]:
    """Switches the effects off in turn; returns each step and the gap after all of them."""
    n = len(pair.q)
    armature_pin = pinocchio_generic.armature(pair.pin_model, pair.names).tolist()
    has = {
        "contacts": f"{pair.full.contact_states} of {n} states have contacts",
        "constraints": f"{pair.full.constraint_states} of {n} states have limit, friction or "
        f"equality rows; limited joints: {[j.name for j in joints if j.limited] or 'none'}",
        "damping": f"damping {[j.damping for j in joints]}",
        "springs": f"stiffness {[j.stiffness for j in joints]}",
        "armature": f"MuJoCo {[j.armature for j in joints]}, Pinocchio {armature_pin}",
        "gravity": f"MuJoCo {pair.gravity_mujoco}, Pinocchio "
        f"{pinocchio_generic.gravity(pair.pin_model)}",
    }
    plain_mj, plain_pin = pair.mujoco(()), pair.rnea(())
    steps = []
    before = pair.gap(())
    off: tuple[str, ...] = ()
    for effect, what, how in STEPS:
        alone_mj, alone_pin = pair.mujoco((effect,)), pair.rnea((effect,))
        off = (*off, effect)
        after = pair.gap(off)
        moved = np.concatenate([plain_mj - alone_mj, plain_pin - alone_pin])
        steps.append(
            Step(
                effect=effect,
                what=what,
                how=how,
                model_has=has[effect],
                torque=float(np.abs(moved).max()),
                alone=Gap.of(alone_mj - alone_pin, pair.names),
                after=after,
                explains=before.max - after.max > bound,
            )
        )
        before = after
    return tuple(steps), before


def _allowed_check(gap: Gap, allow: tuple[str, ...], explained: str, tol: Tolerance) -> Check:
    what = f"with {', '.join(allow)} off" if allow else "as loaded"
    return make_check(
        f"crosscheck: mj_inverse vs RNEA {what}",
        gap.max,
        tol,
        meaning=f"the two libraries give the same joint forces for the file {what}",
        detail=f"largest at {gap.worst_joint}, state {gap.worst_state}; the attribution "
        f"finds the gap explained by: {explained}",
    )


def _closed_form(pair: _Pair) -> ClosedForm:
    arm = mujoco_generic.planar_two_link(pair.mj_model)
    if isinstance(arm, str):
        return ClosedForm(reason=f"not a planar two-link arm: {arm}")
    parts = analytic_inertia.torques(pair.q, pair.qd, pair.qdd, arm)
    # RNEA with MuJoCo's gravity, as the closed form's parameters have it, and no
    # armature: the rigid body alone. mj_inverse without contacts and constraints: the
    # rigid body plus the joint terms (armature, damping, springs).
    rnea = pair.rnea(("armature", "gravity"))
    mujoco_tau = pair.mujoco(("contacts", "constraints"))
    return ClosedForm(
        reason="planar two-hinge arm: parameters read from MuJoCo's compiled model at q = 0",
        arm=arm,
        vs_rnea=float(np.abs(parts.rigid - rnea).max()),
        vs_mujoco=float(np.abs(parts.total - mujoco_tau).max()),
    )


def _closed_form_checks(closed: ClosedForm, tol: Tolerance, n: int) -> list[Check]:
    if closed.arm is None:
        return []
    return [
        make_check(
            f"crosscheck: closed form vs {name}",
            value,
            tol,
            meaning="the two-link dynamics with link inertias (analytic_inertia) give the "
            f"same torques as {name}",
            detail=f"over {n} states; {how}",
        )
        for name, value, how in (
            ("RNEA", closed.vs_rnea, "rigid body only: RNEA's armature zeroed, MuJoCo's gravity"),
            (
                "mj_inverse",
                closed.vs_mujoco,
                "contacts and constraints off in MuJoCo; the closed form adds armature, "
                "damping and springs",
            ),
        )
    ]
