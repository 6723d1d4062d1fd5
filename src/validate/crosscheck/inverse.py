"""Cross-check any model: MuJoCo's `mj_inverse` against Pinocchio's RNEA, and why they differ.

On N seeded random states (q, qd, qdd) both libraries compute the joint forces that
produce qdd. They need not agree as loaded: MuJoCo's inverse dynamics includes contact
and other constraint forces and passive forces (damping, springs, gravity compensation,
fluid), which RNEA does not. The attribution (:mod:`.attribution`) removes each effect
alone and in turn and names the ones the gap is made of. What remains with every effect
removed is the difference in the rigid-body dynamics the two libraries read, which must
be round-off; when it is not, :mod:`.bodies` names the body and quantity that differ.

With `against`, MuJoCo loads one file and Pinocchio another (an MJCF and the URDF it was
converted from): the same comparison, joints matched by name, asks whether the two files
are the same robot.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from validate import provenance
from validate.checks import tolerances
from validate.checks.check import Check, CheckId, Tolerance, crosscheck_allowed_id, make_check
from validate.crosscheck import bodies, closed, erd, kinematics, meshes, reading, refusals, toplevel
from validate.crosscheck.attribution import EFFECTS, Gap, Pair, Step, attribute, model_has, removed
from validate.crosscheck.bodies import Difference
from validate.crosscheck.cautions import Cautions, cautions, self_contact_count
from validate.crosscheck.closed import ClosedForm
from validate.crosscheck.states import (
    QD_MAX,
    QDD_MAX,
    STATES,
    model_format,
    model_states,
    sample_range,
)
from validate.engines import free_joint, inertial, mujoco_model, pinocchio_model
from validate.errors import ValidateError
from validate.provenance import Environment, environment
from validate.results import Command, to_json

# Ranges of the options, refused outside them (bad input, exit 2). Beyond these no robot
# joint moves, and the torques (quadratic in qd) leave the range float64 keeps exact
# to the bounds above.
STATES_MAX = 1_000_000  # a state costs ~0.1 ms per pass: under 10 min for the attribution
QD_LIMIT = 1e3  # [rad/s], ~10^4 rpm
QDD_LIMIT = 1e6  # [rad/s^2]


def check_options(n: int, qd_max: float, qdd_max: float, atol: float, rtol: float | None) -> None:
    """Refuses an option outside its stated range, with one line.

    Raises:
        ValidateError: states outside [1, STATES_MAX]; qd_max or qdd_max not finite in
            [0, QD_LIMIT] / [0, QDD_LIMIT]; atol not finite >= 0; rtol not finite in [0, 1).
    """
    if not 1 <= n <= STATES_MAX:
        raise ValidateError(f"states must be from 1 to {STATES_MAX}, got {n}")
    for name, value, limit, unit in (("qd-max", qd_max, QD_LIMIT, "rad/s"),
                                     ("qdd-max", qdd_max, QDD_LIMIT, "rad/s^2")):  # fmt: skip
        if not (math.isfinite(value) and 0 <= value <= limit):
            raise ValidateError(
                f"--{name} must be finite, from 0 to {limit:g} {unit} (faster than any robot "
                f"joint), got {value:g}"
            )
    if not (math.isfinite(atol) and atol >= 0):
        raise ValidateError(f"--atol must be a finite number >= 0 N*m, got {atol:g}")
    if rtol is not None and not (math.isfinite(rtol) and 0 <= rtol < 1):
        raise ValidateError(f"--rtol must be a finite number in [0, 1), got {rtol:g}")


@dataclass(frozen=True)
class Crosscheck:
    """Everything the cross-check found; `checks` decide `passed`.

    `against` is the file Pinocchio read when it is not `model_path` (None: the same).
    `differences` localize a rigid-body gap: per body and quantity, largest first.
    `cautions` inform on the model (self-collision, huge contact forces), not the verdict.
    `dropped`: the top-level bodies Pinocchio's MJCF parser did not read (None: it read
    them all); `joints` are then the joints both read, `dofs` their degrees of freedom (a
    free joint's 6).
    """

    model_path: str
    model_format: str
    against: str | None
    against_format: str
    against_sha256: str | None
    joints: tuple[str, ...]
    dofs: int
    n_states: int
    seed: int
    qd_max: float
    qdd_max: float
    atol: float
    rtol: float
    gravity_mujoco: tuple[float, float, float]
    gravity_pinocchio: tuple[float, float, float]
    torque_scale: float
    bound: float
    plain: Gap
    steps: tuple[Step, ...]
    remaining: Gap
    explained_by: tuple[str, ...]
    explained_gap: Gap
    differences: tuple[Difference, ...]
    kinematics: kinematics.Kinematics | None
    allow: tuple[str, ...] | None
    allowed_gap: Gap | None
    closed_form: ClosedForm
    checks: tuple[Check, ...]
    notes: tuple[str, ...]
    cautions: Cautions
    environment: Environment
    dropped: toplevel.Dropped | None = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def verdict(self) -> str:
        """One line: whether the libraries agree, which effects explain the gap, what remains."""
        agree = self.plain.max <= self.bound
        head = (
            f"mj_inverse and RNEA agree as loaded (max gap {self.plain.max:.3g} N*m)"
            if agree
            else f"mj_inverse and RNEA differ by up to {self.plain.max:.3g} N*m as loaded"
        )
        if not agree:
            head += f"; explained by: {', '.join(self.explained_by) or 'no removed effect'}"
        head += f"; {self.remaining.max:.3g} N*m remains (bound {self.bound:.3g} N*m)"
        if self.kinematics is not None and not self.kinematics.agree:
            torques = (
                "agree, the kinematics do not"
                if self.remaining.max <= self.bound
                else ("differ, and so do the kinematics")
            )
            head = (f"the torques {torques}: "
                    f"{self.kinematics.mismatches[0].short()}; {head}")  # fmt: skip
        if self.remaining.max > self.bound:
            head += ", unexplained: " + (
                self.differences[0].short()
                if self.differences
                else "the libraries read different rigid-body dynamics, though every body's "
                "mass, centre of mass, inertia and joint placement agree"
            )
        if self.dropped is not None and self.dropped.joints:
            head += "; " + self.dropped.line()
        failed = [c.name for c in self.checks if not c.passed]
        return ("FAIL: " + ", ".join(failed) + "; " if failed else "PASS: ") + head

    def json_fields(self) -> dict[str, Any]:
        """The JSON form: every field, `passed` and the verdict line."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if self.against is None:  # one file: nothing to compare the robot with
            del fields["kinematics"]
        return {"command": Command.CROSSCHECK, **fields, "passed": self.passed,
                "verdict": self.verdict()}  # fmt: skip

    def to_json(self) -> str:
        return to_json(self)


def run(
    path: Path,
    *,
    n: int = STATES,
    seed: int = 0,
    qd_max: float = QD_MAX,
    qdd_max: float = QDD_MAX,
    atol: float = tolerances.CROSSCHECK_ATOL,
    rtol: float | None = None,
    allow: tuple[str, ...] | None = None,
    package_dirs: tuple[Path, ...] = (),
    against: Path | None = None,
) -> Crosscheck:
    """Cross-checks the model at `path` (MJCF or URDF) on `n` seeded random states.

    Args:
        path: The model file MuJoCo loads (and Pinocchio, without `against`).
        n: Number of random states, 1 to STATES_MAX.
        seed: Seed of numpy's default_rng.
        qd_max: Bound of the joint velocities [rad/s], at most QD_LIMIT.
        qdd_max: Bound of the joint accelerations [rad/s^2], at most QDD_LIMIT.
        atol: Absolute part of the agreement bound [N*m].
        rtol: Relative part, times the largest RNEA torque; None: CROSSCHECK_RTOL for
            one file, CROSSCHECK_RTOL_WRITTEN for two (`against`), of checks.tolerances.
        allow: None: judge only the rigid-body dynamics left after the attribution. A
            tuple of effect names (from EFFECTS; () for none): also require agreement
            with only those removed, e.g. () for "as loaded".
        package_dirs: Folders holding the ROS packages a URDF's package:// paths name.
        against: The file Pinocchio loads instead of `path` (e.g. the URDF `path` was
            converted from).

    Raises:
        ValidateError: unreadable model, joints or trees the libraries do not share by
            name, or bad options.
    """
    check_options(n, qd_max, qdd_max, atol, rtol)
    if rtol is None:
        two = against is not None
        rtol = tolerances.CROSSCHECK_RTOL_WRITTEN if two else tolerances.CROSSCHECK_RTOL
    unknown = sorted(set(allow or ()) - set(EFFECTS))
    if unknown:
        raise ValidateError(f"unknown effect {unknown[0]!r}; effects are {', '.join(EFFECTS)}")
    fmt = model_format(path)
    pin_path = against if against is not None else path
    pin_fmt = model_format(pin_path)
    # The URDF's own folder and the one above hold its packages as pybullet_data ships
    # them (franka_panda/meshes/, xarm/xarm_description/).
    near = (path.parent, path.parent.parent)
    dirs = (*package_dirs, *near, *erd.package_dirs()) if fmt == "urdf" else package_dirs
    if fmt == "urdf":
        loaded = meshes.load(path, package_dirs=dirs)
        mj_model, load_warnings, dropped = loaded.model, loaded.warnings, loaded.dropped
    else:
        try:
            mj_model, load_warnings = mujoco_model.load(path, package_dirs=dirs)
        except ValidateError as exc:  # MuJoCo's error, the element it names, and the fix
            raise ValidateError(refusals.mjcf_refusal(path, str(exc)) or str(exc)) from None
        dropped = ()

    joints = mujoco_model.joints(mj_model, free=True)  # free joints: engines.free_joint
    if not joints:
        raise ValidateError(refusals.no_joints(path, fmt, bodies=mj_model.nbody - 1))
    # MuJoCo names the joints Pinocchio merges in a body with several (same file only).
    same = mj_model if against is None else None
    pin_model = pinocchio_model.load(pin_path, fmt=pin_fmt, compiled=same)
    every = tuple(j.name for j in joints)
    pin_names = tuple(pinocchio_model.layout(pin_model))
    lost = toplevel.find(mj_model, every, pin_names, path) if same and fmt == "mjcf" else None
    names = every if lost is None else tuple(n for n in every if n not in lost.joints)
    _match_names(names, pin_names, path, pin_path)
    mj_bodies = {k: b for k, b in inertial.mujoco_bodies(mj_model).items() if k in names}
    pin_bodies = inertial.pinocchio_bodies(pin_model)
    if against is not None and (why := bodies.tree_mismatch(mj_bodies, pin_bodies)):
        raise ValidateError(f"the kinematic trees of {path} and {pin_path} differ: {why}")
    ranges = [sample_range(j) for j in joints]
    states = model_states(joints, n=n, seed=seed, qd_max=qd_max, qdd_max=qdd_max)
    wanted = () if allow is None else (allow,)
    count = self_contact_count(mj_model, urdf=fmt == "urdf")  # fed by the as-loaded pass
    pair = Pair(mj_model, pin_model, names, states, wanted=wanted, visit=count)
    scale = float(np.abs(pair.rnea(())).max())
    tol = tolerances.crosscheck_tolerance(atol, rtol, scale, two_files=against is not None)
    shared = tuple(j for j in joints if j.name in names)
    found = attribute(pair, model_has(pair, shared), bound=tol.value)
    if lost is not None and lost.joints:
        cut = free_joint.coordinates(mj_model, lost.joints)[1]  # their dof columns
        moved = float(np.abs(pair.mujoco_all(EFFECTS)[:, cut]).max())
        lost = dataclasses.replace(lost, torque=moved)
    extra = () if lost is None or not lost.joints else (lost.line(),)
    mjcf = pin_fmt == "mjcf"
    gaps = inertial.parser_gaps(pin_path) if mjcf else None
    free = frozenset(j.name for j in joints if j.kind == "free")  # no axis to compare
    differences = bodies.compare(mj_bodies, pin_bodies, rtol=rtol, mjcf=mjcf, gaps=gaps, free=free)
    differences = reading.explain(
        differences, mj_bodies, pin_bodies, path=path, fmt=fmt, pin_path=pin_path,
        pin_fmt=pin_fmt, rtol=rtol,
    )  # fmt: skip
    where = f"; differs most: {differences[0].line()}" if differences else ""
    where += "".join(f"; {line}" for line in extra)
    check_list = [
        make_check(
            CheckId.CROSSCHECK_RIGID_BODY,
            max(found.remaining.max, 0.0 if lost is None else lost.torque),
            tol,
            meaning=f"with {removed(EFFECTS)}, mj_inverse and RNEA give the same joint "
            "forces on every state (on a joint only one library reads, the other's is none)",
            detail=f"largest at {found.remaining.worst_joint}, state "
            f"{found.remaining.worst_state}, over {n} states{where}",
            cause=toplevel.CAUSE if extra else "",
        )
    ]
    allowed_gap = None if allow is None else pair.gap(tuple(allow))
    if allow is not None and allowed_gap is not None:
        check_list.insert(0, _allowed_check(allowed_gap, tuple(allow), found, tol))
    closed_form = closed.closed_form(pair)
    check_list += closed.checks(closed_form, tol, n)
    robots = None
    if against is not None:
        spans = dict(zip(names, ranges, strict=True))
        robots = kinematics.compare(mj_model, pin_model, mj_bodies, pin_bodies, spans, free=free)
        check_list.append(kinematics.check(robots))
    g_mj, g_pin = pair.gravity_mujoco, pinocchio_model.gravity(pin_model)
    notes = list(load_warnings) + list(pair.full.warnings)
    if lost is not None and not lost.joints:
        notes.append(lost.line())
    if dropped:
        notes.append(
            f"{len(dropped)} visual or collision meshes MuJoCo cannot decode or refuses were "
            f"dropped for the dynamics comparison (contacts with them are not compared): "
            f"{', '.join(dropped[:5])}{', ...' if len(dropped) > 5 else ''}"
        )
    if pin_fmt == "mjcf" and g_mj != g_pin:
        notes.append(
            "Pinocchio's MJCF parser does not read <option gravity>: its model keeps "
            f"{g_pin}; copy MuJoCo's {g_mj} into model.gravity.linear"
        )
    return Crosscheck(
        model_path=str(path), model_format=fmt,
        against=None if against is None else str(against), against_format=pin_fmt,
        against_sha256=None if against is None else provenance.sha256(against),
        joints=names, dofs=len(pair.labels), n_states=n, seed=seed, qd_max=qd_max,
        qdd_max=qdd_max, atol=atol, rtol=rtol,
        gravity_mujoco=g_mj, gravity_pinocchio=g_pin, torque_scale=scale, bound=tol.value,
        plain=pair.gap(()), steps=found.steps, remaining=found.remaining,
        explained_by=found.explained_by, explained_gap=found.explained_gap,
        differences=differences, kinematics=robots, allow=None if allow is None else tuple(allow),
        allowed_gap=allowed_gap, closed_form=closed_form, checks=tuple(check_list),
        notes=tuple(notes), environment=environment(path),
        cautions=cautions(mj_model, n, count, found.steps), dropped=lost,
    )  # fmt: skip


def _match_names(
    mujoco_names: tuple[str, ...], pin_names: tuple[str, ...], path: Path, pin_path: Path
) -> None:
    if sorted(mujoco_names) != sorted(pin_names):
        only_mj = sorted(set(mujoco_names) - set(pin_names))
        only_pin = sorted(set(pin_names) - set(mujoco_names))
        hint = (
            " (Pinocchio's MJCF parser reads only the first top-level body)"
            if path == pin_path
            else ""
        )
        raise ValidateError(
            f"MuJoCo ({path}) and Pinocchio ({pin_path}) read different joints: only in "
            f"MuJoCo {only_mj}, only in Pinocchio {only_pin}{hint}; joints are matched by name"
        )


def _allowed_check(gap: Gap, allow: tuple[str, ...], found: Any, tol: Tolerance) -> Check:
    """Agreement with only the allowed effects removed.

    Its value is the larger of the gap left and the size of every effect the gap is made
    of that is not allowed: allowing exactly the effects named passes (their removal
    leaves the rigid-body gap), allowing fewer fails and names the missing ones.
    """
    sizes = {s.effect: max(s.moves_alone, s.moves_in_turn) for s in found.steps}
    missing = [e for e in found.explained_by if e not in allow]
    value = max([gap.max, *(sizes[e] for e in missing)])
    detail = f"largest at {gap.worst_joint}, state {gap.worst_state}; the gap is made of: "
    detail += ", ".join(found.explained_by) or "no removed effect"
    if missing:
        detail += "; not allowed: " + ", ".join(
            f"{e} (moves it by {sizes[e]:.3g} N*m)" for e in missing
        )
    return make_check(
        crosscheck_allowed_id(removed(allow)),
        value,
        tol,
        meaning=f"the two libraries give the same joint forces with {removed(allow)} "
        "(only the effects the model means to have removed)",
        detail=detail,
    )
