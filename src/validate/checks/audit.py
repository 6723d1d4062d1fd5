"""The model audit: the model file encodes the scenario's arm, placed and driven as the book's."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from validate.arm import closed_form
from validate.arm.closed_form import DynamicsTerms, TorqueParts
from validate.arm.params import UNITS, Arm
from validate.arrays import FloatArray
from validate.checks import tolerances, tolerances_effect
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.stage import Evidence, Stage
from validate.checks.torques import parts_scale
from validate.engines import mujoco_effects, mujoco_model
from validate.engines.mujoco_arm import ArmFacts
from validate.task.plan import Plan

# The arm configurations (theta1, theta2) [rad] at which the identified arm's M and G are
# held to MuJoCo's, fixed before any run: theta2 over a whole turn, so cos theta2 (in M11
# and M12) and sin theta2 take both signs, and theta1 with it, so that gravity's cos theta1
# and cos(theta1 + theta2) do; none is a multiple of pi/2 but the straight arm.
IDENTIFICATION_THETA = ((0.0, 0.0), (0.7, 1.2), (-1.9, 2.5), (2.6, -0.8), (-0.4, -2.9))


def audit_parameters(model: Arm, scenario: Arm) -> Check:
    """The model's l1, l2, m1, m2, g against the scenario's, by relative difference."""
    # Signed, so the detail says which way the model is off.
    deviations = {
        key: (getattr(model, key) - getattr(scenario, key)) / abs(getattr(scenario, key))
        for key in UNITS
    }
    worst = max(abs(d) for d in deviations.values())
    off = [
        f"{key}: model {getattr(model, key):.10g} {UNITS[key]}, scenario "
        f"{getattr(scenario, key):.10g} {UNITS[key]} ({deviations[key]:+.3g} relative)"
        for key in UNITS
        if abs(deviations[key]) > tolerances.ARM_PARAMETERS.value
    ]
    detail = "; ".join(off) if off else "l1, l2, m1, m2 and g match the scenario"
    return make_check(
        CheckId.ARM_PARAMETERS,
        worst,
        tolerances.ARM_PARAMETERS,
        meaning="the model file encodes the scenario's lengths, masses and gravity",
        detail=detail,
    )


def position_atol(arm: Arm) -> float:
    """The distance [m] within which a point is "at" another: POSITION_RTOL of the reach."""
    return tolerances.POSITION_RTOL * (arm.l1 + arm.l2)


def stray_masses(f: ArmFacts) -> list[str]:
    """The bodies whose mass sits neither on joint 2's axis nor at the end effector (nor,
    on link 1, on joint 1's axis, where it never moves), one clause each naming the body.

    A mass m anywhere within the arm's reach adds at most m (l1 + l2)^2 to an entry of M
    (and less, relative, to G): one that adds no more than the point-mass limit admits of
    a pseudo-inertia, PSEUDO_INERTIA_MAX (m1 + m2) l^2, does nothing on the arm, however
    far from a point it sits (a 1e-14 kg speck of a welded frame).
    """
    atol = position_atol(f.arm)
    reach = f.arm.l1 + f.arm.l2
    inert = tolerances.PSEUDO_INERTIA_MAX * _arm_inertia(f.arm) / reach**2
    return [
        f"body '{b.body}' (link {b.joint}) holds {b.mass:.6g} kg {b.offset:.3g} m from {b.at}"
        for b in f.masses
        if b.mass > inert and b.offset > atol
    ]


def _arm_inertia(arm: Arm) -> float:
    """(m1 + m2) l^2 [kg*m^2], l the shorter link: the scale of the arm's inertial torques
    per unit acceleration, against which a body's own inertia or a stray mass is judged."""
    return (arm.m1 + arm.m2) * min(arm.l1, arm.l2) ** 2


def spread_masses(f: ArmFacts) -> list[str]:
    """The bodies whose own inertia is too large for a point mass, one clause each.

    The book's masses are points: a body's inertia I about its own centre adds I alpha to
    the torques beside the point masses' m l^2 alpha. It is judged against the arm's
    (m1 + m2) l^2, l the shorter link (the smallest lever): the torques it is added to,
    so a near-massless body with a near-zero inertia (1e-14 kg, 1e-12 kg*m^2) is as inert
    as it is, whatever its own mass.
    """
    scale = _arm_inertia(f.arm)
    found = []
    for b in f.masses:
        if b.inertia <= tolerances.PSEUDO_INERTIA_MAX * scale:
            continue
        found.append(
            f"body '{b.body}' has inertia {b.inertia:.3g} kg*m^2 "
            f"({b.inertia / scale:.3g} (m1 + m2) l^2)"
        )
    return found


@dataclass(frozen=True)
class TaskEffects:
    """What the model's settings do over the task's states (engines/mujoco_effects).

    Attributes:
        settings: Setting of mujoco_effects.SETTINGS -> the largest joint force it adds
            at the task's states [N*m].
        actuator: The largest |qfrc_actuator - tau| for the task's torques [N*m].
        tolerance: The bound under which an effect is none (tolerances_effect.effect_tolerance).
    """

    settings: dict[str, float]
    actuator: float
    tolerance: Tolerance

    def inert(self, setting: str) -> bool:
        return self.settings[setting] <= self.tolerance.value

    def size(self, setting: str) -> str:
        """The effect as a clause: what it adds on the task."""
        return f"adds up to {self.settings[setting]:.3g} N*m on the task"


def _assumptions(f: ArmFacts, e: TaskEffects) -> list[tuple[str, bool, str]]:
    """(assumption, holds, what the model has) for each of the book's "off" switches.

    A switch that MuJoCo computes a force for holds when that force is none over the
    task's states (`e`): a damping its flag switches off, a limit the arm never reaches,
    gravity along the hinge axes, a `ctrlrange` wider than every torque of the task. The
    geometry (where masses sit, the axes, the zero angles) is read at theta = 0.
    """
    stray, spread = stray_masses(f), spread_masses(f)
    motors_apply = e.actuator <= e.tolerance.value
    off = f"the motors apply up to {e.actuator:.3g} N*m off the task's torques"

    def motor(name: str, plain: bool, have: str) -> tuple[str, bool, str]:
        # An actuator setting holds when the motors apply the task's torques, or when it
        # is the book's (the gap is then another setting's).
        return (name, motors_apply or plain, f"{have}: {off}")

    def effect(name: str, setting: str, have: str) -> tuple[str, bool, str]:
        return (name, e.inert(setting), f"{have} {e.size(setting)}")

    n = np.array(f.hinge_axes[0]) / np.linalg.norm(f.hinge_axes[0])
    base = np.array(f.base)
    base_in_plane = float(np.linalg.norm(base - (base @ n) * n))
    other_motor = not (f.motor_settings or f.actuator_dynamics or f.bias)
    return [
        effect("gravity along -y", "gravity direction", f"gravity = {f.gravity} m/s^2,"),
        (
            "hinge axes along +z",
            all(
                np.allclose(a, (0, 0, 1), rtol=0, atol=tolerances.EXACT_ATOL) for a in f.hinge_axes
            ),
            f"axes = {f.hinge_axes}",
        ),
        (
            "masses only at joint 2 (m1) and at the end effector (m2)",
            not stray,
            "; ".join(stray),
        ),
        (
            f"point masses (inertia <= {tolerances.PSEUDO_INERTIA_MAX:g} (m1 + m2) l^2, l the "
            "shorter link)",
            not spread,
            "; ".join(spread),
        ),
        effect("no joint damping", "damping", f"damping = {f.damping} N*m*s/rad"),
        effect("no armature", "armature", f"armature = {f.armature} kg*m^2"),
        effect("no friction loss", "frictionloss", f"frictionloss = {f.frictionloss} N*m"),
        effect("no joint springs", "springs", f"stiffness = {f.stiffness} N*m/rad"),
        effect("no joint limits", "limits", f"limited = {f.limited}:"),
        effect("no contacts", "contacts", "contacts"),
        motor(
            "motor gear 1",
            all(abs(g - 1) <= tolerances.EXACT_ATOL for g in f.gear)
            and f.gear_extra <= tolerances.EXACT_ATOL,
            f"gear = {f.gear}",
        ),
        motor(
            "plain torque motors",
            all(abs(g - 1) <= tolerances.EXACT_ATOL for g in f.gain) and other_motor,
            "; ".join([f"gain = {f.gain}, bias = {f.bias}", *f.motor_settings]),
        ),
        motor("no control limits", not any(f.ctrl_limited), f"ctrllimited = {f.ctrl_limited}"),
        motor("no force limits", not any(f.force_limited), f"forcelimited = {f.force_limited}"),
        effect("no fluid forces", "fluid", f"density/viscosity up to {f.fluid}"),
        (
            "joint 1 at the origin",
            base_in_plane <= position_atol(f.arm),
            f"joint 1 at {f.base} m, {base_in_plane:.3g} m from the hinge axis through the origin",
        ),
        (
            "angles from +x (both links along +x at theta = 0)",
            max(abs(a) for a in f.zero_angles) <= tolerances.EXACT_ATOL,
            f"at theta = 0 link 1 points {f.zero_angles[0]:.6g} rad from +x and link 2 "
            f"{f.zero_angles[1]:.6g} rad from link 1",
        ),
        (
            "gravity and actuation enabled",
            "mjDSBL_GRAVITY" not in f.disabled
            and ("mjDSBL_ACTUATION" not in f.disabled or motors_apply),
            f"disabled: {', '.join(f.disabled)}",
        ),
        effect("no gravity compensation", "gravcomp", f"gravcomp up to {f.gravcomp}"),
        motor(
            "motors without dynamics",
            not f.actuator_dynamics,
            "an actuator has activation dynamics or a non-fixed gain",
        ),
        effect(
            "no equality constraints, tendons or contact pairs",
            "equality",
            f"{f.constraints} equality constraints, tendons and contact pairs; equality",
        ),
    ]


def audit_assumptions(f: ArmFacts, effects: TaskEffects) -> Check:
    """The book's modelling assumptions, each of which the model must keep on the task."""
    items = _assumptions(f, effects)
    broken = [f"{name}: {have}" for name, holds, have in items if not holds]
    detail = "; ".join(broken) if broken else f"all {len(items)} assumptions hold on the task"
    return make_check(
        CheckId.ASSUMPTIONS,
        len(broken),
        tolerances.ASSUMPTIONS,
        meaning="the arm is placed and driven as the book's: base at the origin, angles from "
        "+x, point masses at joint 2 and the end effector only, gravity acting, plain torque "
        "motors, and no contacts, limits, damping, armature, friction, springs or constraints "
        "acting on the task (a setting that does nothing on the task's states keeps them)",
        detail=detail,
    )


def audit_forward(
    book: DynamicsTerms, qacc: FloatArray, tau: FloatArray, t: FloatArray, scale: float
) -> Check:
    """MuJoCo's forward dynamics for the task's torques against the identified arm's.

    Args:
        book: closed_form.terms of the identified arm at the states, shape (n, 2[, 2]).
        qacc: MuJoCo's qacc for the controls of `tau` at the same states [rad/s^2].
        tau: The torques applied [N*m], shape (n, 2).
        t: Each state's time on the task [s], shape (n,).
        scale: The task's largest torque or torque part [N*m].
    """
    residual = np.einsum("nij,nj->ni", book.mass, qacc) + book.velocity + book.gravity - tau
    worst = np.abs(residual)
    k, j = np.unravel_index(int(np.argmax(worst)), worst.shape)
    value = float(worst.max()) / scale
    return make_check(
        CheckId.FORWARD_DYNAMICS,
        value,
        tolerances_effect.FORWARD_DYNAMICS,
        meaning="MuJoCo, given the controls of the task's torques, accelerates the arm as the "
        "book's arm: M qacc + c + G = tau over the task's states and a neighbourhood of them "
        "(whatever the file writes, this is what it does)",
        detail=f"largest at joint {j + 1}, t = {t[k]:.3f} s: {worst[k, j]:.3g} N*m of "
        f"{scale:.4g} N*m",
    )


def _relative_gap(book: FloatArray, engine: FloatArray) -> tuple[float, int]:
    """max |engine - book| over max |book| (0 when both vanish), and the worst flat index."""
    diff = np.abs(engine - book)
    worst = int(np.argmax(diff))
    scale = float(np.abs(book).max())
    if scale == 0.0:
        return (0.0 if diff.max() == 0.0 else math.inf), worst
    return float(diff.max()) / scale, worst


def audit_identification(book: DynamicsTerms, engine: DynamicsTerms) -> Check:
    """The identified arm's M(theta) and G(theta) against MuJoCo's, at IDENTIFICATION_THETA.

    Args:
        book: closed_form.terms of the identified arm at IDENTIFICATION_THETA.
        engine: MuJoCo's terms (mujoco_model.dynamics_terms) at the same states.
    """
    mass, k_mass = _relative_gap(book.mass, engine.mass)
    gravity, k_gravity = _relative_gap(book.gravity, engine.gravity)
    if mass >= gravity:
        k, ij = divmod(k_mass, 4)
        where = f"M{ij // 2 + 1}{ij % 2 + 1} (mass matrix) gap {mass:.3g} of max |M|"
    else:
        k, j = divmod(k_gravity, 2)
        where = f"G{j + 1} (gravity) gap {gravity:.3g} of max |G|"
    theta = IDENTIFICATION_THETA[k]
    return make_check(
        CheckId.IDENTIFICATION,
        max(mass, gravity),
        tolerances.IDENTIFICATION,
        meaning="the arm identified in the model (l1, l2, m1, m2, g) is the arm MuJoCo "
        f"simulates: its M and G by (3.14)/(3.21) are MuJoCo's at {len(IDENTIFICATION_THETA)} "
        "configurations",
        detail=f"largest: {where}, at theta = ({theta[0]:g}, {theta[1]:g}) rad",
    )


@dataclass(frozen=True)
class Audit:
    """The model audit's four checks."""

    parameters: Check
    identification: Check
    forward: Check
    assumptions: Check


# The neighbourhood of the task's states the forward dynamics are held on: each state
# moved by up to NEIGHBOURHOOD rad in angle and NEIGHBOURHOOD of the largest rate in rate
# (a fixed seed), so a setting that acts only off the exact path (a limit grazed, a
# dead band) shows, while one the task never comes near does not.
NEIGHBOURHOOD = 1e-3
_SEED = 0


def _neighbourhood(q: FloatArray, qd: FloatArray) -> tuple[FloatArray, FloatArray]:
    rng = np.random.default_rng(_SEED)
    rate = max(float(np.abs(qd).max()), 1.0)
    dq = rng.uniform(-NEIGHBOURHOOD, NEIGHBOURHOOD, q.shape)
    dqd = rng.uniform(-NEIGHBOURHOOD, NEIGHBOURHOOD, qd.shape) * rate
    return np.concatenate([q, q + dq]), np.concatenate([qd, qd + dqd])


def task_effects(
    model: mujoco_model.Model,
    states: tuple[FloatArray, FloatArray, FloatArray],
    actuator_gap: FloatArray,
    scale: float,
) -> TaskEffects:
    """What the model's settings do on the task.

    Args:
        model: The compiled arm.
        states: The task's (theta, omega, alpha) [rad], [rad/s], [rad/s^2], each (n, 2).
        actuator_gap: What the motors apply beyond the task's torques [N*m], shape (m, 2)
            (mujoco_effects.forward).
        scale: The task's largest torque or torque part [N*m].
    """
    settings = mujoco_effects.setting_effects(model, *states)
    return TaskEffects(
        settings={name: float(np.abs(f).max()) for name, f in settings.items()},
        actuator=float(np.abs(actuator_gap).max()),
        tolerance=tolerances_effect.effect_tolerance(scale),
    )


def audit_model(
    model: mujoco_model.Model, facts: ArmFacts, plan: Plan, parts: TorqueParts, scenario: Arm
) -> Audit:
    """The model audit of `model` on the task `plan`, whose states' book torques are
    `parts`, against the `scenario`'s arm."""
    theta = np.array(IDENTIFICATION_THETA)
    still = np.zeros_like(theta)
    engine, _ = mujoco_model.dynamics_terms(model, theta, still)
    s, arm = plan.states, facts.arm
    q, qd = _neighbourhood(s.theta, s.omega)
    tau = np.concatenate([parts.total, parts.total])
    motion = mujoco_effects.forward(model, q, qd, tau)
    times = np.concatenate([s.t, s.t])
    scale = parts_scale(parts)
    return Audit(
        parameters=audit_parameters(arm, scenario),
        identification=audit_identification(closed_form.terms(theta, still, arm), engine),
        forward=audit_forward(closed_form.terms(q, qd, arm), motion.qacc, tau, times, scale),
        assumptions=audit_assumptions(
            facts, task_effects(model, (s.theta, s.omega, s.alpha), motion.actuator_gap, scale)
        ),
    )


class AuditStage(Stage):
    """The model file encodes the scenario's arm, is that arm to MuJoCo, does on the task
    what the book's arm does, and keeps the book's assumptions there."""

    def run(self, evidence: Evidence) -> Audit:
        e = evidence
        return audit_model(e.model, e.facts, e.plan, e.parts, e.scenario.arm)

    def checks(self, result: Audit, evidence: Evidence) -> tuple[Check, ...]:
        return (result.parameters, result.identification, result.forward, result.assumptions)
