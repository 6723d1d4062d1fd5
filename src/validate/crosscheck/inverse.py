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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from validate.arm import link_inertia
from validate.arm.link_inertia import PlanarTwoLink
from validate.checks.check import Check, CheckId, Tolerance, crosscheck_allowed_id, make_check
from validate.crosscheck import erd
from validate.crosscheck.attribution import EFFECTS, Gap, Pair, Step, attribute
from validate.crosscheck.states import (
    QD_MAX,
    QDD_MAX,
    STATES,
    model_format,
    sample_range,
    sample_states,
)
from validate.engines import mujoco_arm, mujoco_model, pinocchio_model
from validate.errors import ValidateError
from validate.provenance import Environment, environment
from validate.results import to_json

# The agreement bound is ATOL + RTOL * max|tau|. Round-off through two recursive
# algorithms is ~1e-15 of the torques (measured: 3e-16 N*m on the double pendulum,
# 6e-14 relative on the book's arm); 1e-9 relative leaves five orders of margin, and a
# 1e-6 relative error in any mass, length or inertia exceeds it. ATOL is a floor for
# models whose torques nearly vanish.
ATOL = 1e-9  # [N*m]
RTOL = 1e-9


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

    def json_fields(self) -> dict[str, Any]:
        """The JSON form: every field, `passed`, `explained_by` and the verdict line."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {
            **fields,
            "passed": self.passed,
            "explained_by": self.explained_by,
            "verdict": self.verdict(),
        }

    def to_json(self) -> str:
        return to_json(self)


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
    mj_model, load_warnings = mujoco_model.load(path, package_dirs=dirs)
    joints = mujoco_model.joints(mj_model)
    if not joints:
        raise ValidateError(f"model file {path} has no joints: there is no dynamics to compare")
    pin_model = pinocchio_model.load(path, fmt=fmt)
    names = tuple(j.name for j in joints)
    _match_names(names, tuple(pinocchio_model.layout(pin_model)), path)
    ranges = [sample_range(j) for j in joints]
    states = sample_states(ranges, n=n, seed=seed, qd_max=qd_max, qdd_max=qdd_max)
    pair = Pair(mj_model, pin_model, names, states)
    scale = float(np.abs(pair.rnea(())).max())
    tol = Tolerance(
        atol + rtol * scale,
        "N*m",
        f"atol {atol:g} N*m + rtol {rtol:g} x the largest RNEA torque {scale:.3g} N*m: "
        "round-off through two recursive algorithms is ~1e-15 relative; a 1e-6 relative "
        "error in a mass, length or inertia exceeds it",
    )
    steps, remaining = attribute(pair, joints, bound=tol.value)
    closed = _closed_form(pair)
    check_list = [
        make_check(
            CheckId.CROSSCHECK_RIGID_BODY,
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
    g_mj, g_pin = pair.gravity_mujoco, pinocchio_model.gravity(pin_model)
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


def _allowed_check(gap: Gap, allow: tuple[str, ...], explained: str, tol: Tolerance) -> Check:
    what = f"with {', '.join(allow)} off" if allow else "as loaded"
    return make_check(
        crosscheck_allowed_id(allow),
        gap.max,
        tol,
        meaning=f"the two libraries give the same joint forces for the file {what}",
        detail=f"largest at {gap.worst_joint}, state {gap.worst_state}; the attribution "
        f"finds the gap explained by: {explained}",
    )


def _closed_form(pair: Pair) -> ClosedForm:
    arm = mujoco_arm.planar_two_link(pair.mj_model)
    if isinstance(arm, str):
        return ClosedForm(reason=f"not a planar two-link arm: {arm}")
    parts = link_inertia.torques(pair.q, pair.qd, pair.qdd, arm)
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
            check_id,
            value,
            tol,
            meaning="the two-link dynamics with link inertias (analytic_inertia) give the "
            f"same torques as {name}",
            detail=f"over {n} states; {how}",
        )
        for check_id, name, value, how in (
            (
                CheckId.CROSSCHECK_CLOSED_FORM_RNEA,
                "RNEA",
                closed.vs_rnea,
                "rigid body only: RNEA's armature zeroed, MuJoCo's gravity",
            ),
            (
                CheckId.CROSSCHECK_CLOSED_FORM_MJ_INVERSE,
                "mj_inverse",
                closed.vs_mujoco,
                "contacts and constraints off in MuJoCo; the closed form adds armature, "
                "damping and springs",
            ),
        )
    ]
