"""MuJoCo adapter: load and describe the MJCF arm, inverse dynamics, open-loop rollouts.

Only this module and :mod:`validate.engines.pinocchio_engine` import an engine. Everything
they return is numpy arrays or frozen dataclasses of plain numbers.
"""

from __future__ import annotations

import contextlib
import copy
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from validate.arrays import FloatArray
from validate.errors import ValidateError
from validate.facts import ModelFacts
from validate.scenario import Arm
from validate.terms import DynamicsTerms, RoundTrip

SITE_NAME = "end_effector"
INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
_STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def load(path: str | Path) -> mujoco.MjModel:
    """Compiles an MJCF file; refuses anything that is not a two-hinge planar arm.

    Raises:
        ValidateError: unreadable file, compile error, or the wrong structure.
    """
    path = Path(path)
    if not path.exists():
        raise ValidateError(f"model file {path} does not exist; pass --model PATH to an MJCF file")
    if not path.is_file():
        raise ValidateError(f"model file {path} is not a file; pass --model PATH to an MJCF file")
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except (ValueError, OSError) as exc:
        why = " ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise ValidateError(
            f"model file {path} does not compile in MuJoCo: {why or type(exc).__name__}"
        ) from None
    _check_structure(model, path)
    return model


def _check_structure(model: mujoco.MjModel, path: Path) -> None:
    def refuse(why: str) -> None:
        raise ValidateError(
            f"model file {path} is not a planar arm of two parallel hinges with an "
            f"'{SITE_NAME}' site: {why}"
        )

    hinge = mujoco.mjtJoint.mjJNT_HINGE
    if model.njnt != 2 or model.nv != 2 or any(model.jnt_type != hinge):
        refuse(f"it has {model.njnt} joints of types {list(model.jnt_type)}, not 2 hinges")
    body1, body2 = (int(b) for b in model.jnt_bodyid)
    if model.body_parentid[body2] != body1:
        refuse("joint 2's body is not a child of joint 1's body")
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE_NAME)
    if site < 0:
        refuse(f"it has no site named '{SITE_NAME}'")
    if model.site_bodyid[site] not in _subtree(model, body2):
        refuse(f"site '{SITE_NAME}' does not move with joint 2")
    if model.nu != 2 or any(model.actuator_trntype != mujoco.mjtTrn.mjTRN_JOINT):
        refuse(f"it has {model.nu} actuators, not one joint motor per hinge")
    if sorted(int(j) for j in model.actuator_trnid[:, 0]) != [0, 1]:
        refuse("its actuators do not drive joint 1 and joint 2 once each")
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    axes = data.xaxis
    if np.linalg.norm(np.cross(axes[0], axes[1])) > 1e-9:
        refuse(f"the hinge axes {axes[0].round(6)} and {axes[1].round(6)} are not parallel")


def _subtree(model: mujoco.MjModel, root: int) -> set[int]:
    bodies = {root}
    for b in range(root + 1, model.nbody):
        if model.body_parentid[b] in bodies:
            bodies.add(b)
    return bodies


def facts(model: mujoco.MjModel) -> ModelFacts:
    """Reads the arm's parameters and the model's "off" switches at q = 0."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    body1, body2 = (int(b) for b in model.jnt_bodyid)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE_NAME)
    joint1, joint2 = data.xanchor[0], data.xanchor[1]
    tip = data.site_xpos[site]
    group2 = _subtree(model, body2)
    group1 = _subtree(model, body1) - group2
    m1, com1 = _mass_and_com(model, data, group1)
    m2, com2 = _mass_and_com(model, data, group2)
    gravity = tuple(float(x) for x in model.opt.gravity)
    moving = sorted(group1 | group2)
    order = np.argsort(model.actuator_trnid[:, 0])
    contacts_on = not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    can_collide = bool(np.any(model.geom_contype != 0) and np.any(model.geom_conaffinity != 0))
    return ModelFacts(
        arm=Arm(
            l1=float(np.linalg.norm(joint2 - joint1)),
            l2=float(np.linalg.norm(tip - joint2)),
            m1=m1,
            m2=m2,
            g=-gravity[1],
        ),
        gravity=(gravity[0], gravity[1], gravity[2]),
        hinge_axes=tuple((float(a[0]), float(a[1]), float(a[2])) for a in data.xaxis),
        m1_offset=float(np.linalg.norm(com1 - joint2)) if m1 > 0 else 0.0,
        m2_offset=float(np.linalg.norm(com2 - tip)) if m2 > 0 else 0.0,
        max_inertia=float(model.body_inertia[moving].max()),
        damping=tuple(float(x) for x in model.dof_damping),
        armature=tuple(float(x) for x in model.dof_armature),
        frictionloss=tuple(float(x) for x in model.dof_frictionloss),
        stiffness=tuple(float(x) for x in model.jnt_stiffness),
        limited=tuple(bool(x) for x in model.jnt_limited),
        contact_pairs=bool(contacts_on and can_collide),
        gear=tuple(float(x) for x in model.actuator_gear[order, 0]),
        gear_extra=float(np.abs(model.actuator_gear[:, 1:]).max()),
        gain=tuple(float(x) for x in model.actuator_gainprm[order, 0]),
        bias=bool(np.any(model.actuator_biastype != 0)),
        ctrl_limited=tuple(bool(x) for x in model.actuator_ctrllimited[order]),
        force_limited=tuple(bool(x) for x in model.actuator_forcelimited[order]),
        fluid=float(max(abs(model.opt.density), abs(model.opt.viscosity))),
        timestep=float(model.opt.timestep),
    )


def _mass_and_com(
    model: mujoco.MjModel, data: mujoco.MjData, bodies: set[int]
) -> tuple[float, FloatArray]:
    ids = sorted(bodies)
    masses = model.body_mass[ids]
    total = float(masses.sum())
    if total == 0:
        return 0.0, np.zeros(3)
    return total, (masses[:, None] * data.xipos[ids]).sum(axis=0) / total


def inverse_dynamics(
    model: mujoco.MjModel, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> tuple[FloatArray, tuple[str, ...]]:
    """Joint forces for given motions by `mj_inverse`.

    `mj_inverse` reads whatever `qacc` holds, so it is set for every state. The result
    is `qfrc_inverse`: the generalized force the actuators must supply, i.e. the joint
    torque for a gear-1 motor.

    Args:
        model: The compiled arm.
        q, qd, qdd: Joint positions [rad], velocities [rad/s] and accelerations
            [rad/s^2], each shape (n, 2).

    Returns:
        (tau, warnings): tau in [N*m], shape (n, 2); the names of MuJoCo warnings raised.
    """
    n = _same_shape(q=q, qd=qd, qdd=qdd)
    data = mujoco.MjData(model)
    tau = np.empty((n, model.nv))
    with warning_texts() as texts:
        for k in range(n):
            data.qpos[:] = q[k]
            data.qvel[:] = qd[k]
            data.qacc[:] = qdd[k]
            mujoco.mj_inverse(model, data)
            tau[k] = data.qfrc_inverse
    return tau, warnings(data, texts)


@dataclass(frozen=True)
class Rollout:
    """An open-loop run; arrays cover the initial state and every step, length n + 1.

    Attributes:
        t: Times in [s], shape (n + 1,).
        qpos: Joint angles [rad], shape (n + 1, 2).
        qvel: Joint rates [rad/s], shape (n + 1, 2).
        site: End-effector site position (x, y) in [m], recomputed from qpos, shape (n + 1, 2).
        warnings: Names of MuJoCo warnings raised during the run, with counts.
    """

    t: FloatArray
    qpos: FloatArray
    qvel: FloatArray
    site: FloatArray
    warnings: tuple[str, ...]


def simulate(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrl: FloatArray,
    *,
    dt: float,
    integrator: str,
) -> Rollout:
    """Runs MuJoCo open loop with `mujoco.rollout` over precomputed controls.

    Each control row is held over its whole step (MuJoCo's RK4 included: `ctrl` does not
    change between stages).

    Args:
        model: The compiled arm; its timestep and integrator are set on a copy.
        qpos0: Initial joint angles [rad], shape (2,).
        qvel0: Initial joint rates [rad/s], shape (2,).
        ctrl: Motor controls [N*m], shape (n, 2); row k acts on step k.
        dt: Timestep in [s].
        integrator: One of "euler", "implicitfast", "rk4".
    """
    if ctrl.ndim != 2 or ctrl.shape[1] != model.nu:
        raise ValueError(f"ctrl must have shape (n, {model.nu}), got {ctrl.shape}")
    run_model = _run_model(model, dt=dt, integrator=integrator)
    data = mujoco.MjData(run_model)
    initial = _initial_state(run_model, qpos0, qvel0, data=data)
    with warning_texts() as texts:
        state, _ = mj_rollout.rollout(run_model, data, initial[None], ctrl[None])
    t, qpos, qvel = _split_state(run_model, np.concatenate([initial[None], state[0]]))
    run_warnings = warnings(data, texts)
    # After an RK4 step, site_xpos belongs to the last stage, not to the new state:
    # measure from the recorded qpos. The run's MjData is reused (a new one costs ~0.5 ms).
    site = site_positions(run_model, qpos, data=data)
    return Rollout(t=t, qpos=qpos, qvel=qvel, site=site, warnings=run_warnings)


def site_positions(
    model: mujoco.MjModel, qpos: FloatArray, *, data: mujoco.MjData | None = None
) -> FloatArray:
    """End-effector site (x, y) in [m] by MuJoCo's forward kinematics, shape (n, 2).

    Args:
        model: The compiled arm.
        qpos: Joint angles [rad], shape (n, 2).
        data: MjData of `model` to compute in (its qpos and kinematics are overwritten);
            a new one when None.
    """
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE_NAME)
    data = mujoco.MjData(model) if data is None else data
    # Views taken once: every MjData attribute access builds a new array, which made up
    # half the cost of this loop.
    qpos_now, site_xpos = data.qpos, data.site_xpos
    out = np.empty((len(qpos), 2))
    for k in range(len(qpos)):
        qpos_now[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        out[k] = site_xpos[site, :2]
    return out


@contextlib.contextmanager
def warning_texts() -> Iterator[list[str]]:
    """Collects the text of MuJoCo's warnings while the block runs.

    MuJoCo's default handler prints each warning and appends it to MUJOCO_LOG.TXT in the
    working directory; the harness reports warnings as a failing check instead.
    """
    texts: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(texts.append)
    try:
        yield texts
    finally:
        mujoco.set_mju_user_warning(previous)


def warnings(data: mujoco.MjData, texts: Sequence[str] = ()) -> tuple[str, ...]:
    """MuJoCo warnings counted in `data`, as 'mjWARN_NAME (count)', then each distinct text."""
    found = []
    for w in mujoco.mjtWarning.__members__.values():
        if int(w) >= len(data.warning):
            continue
        count = int(data.warning[int(w)].number)
        if count:
            found.append(f"{w.name} ({count}x)")
    return tuple(found) + tuple(dict.fromkeys(t.strip() for t in texts))


def _same_shape(**arrays: FloatArray) -> int:
    shapes = {name: np.shape(a) for name, a in arrays.items()}
    first = next(iter(shapes.values()))
    if len(first) != 2 or first[1] != 2 or any(s != first for s in shapes.values()):
        raise ValueError(f"expected equal shapes (n, 2), got {shapes}")
    return first[0]


# --- Verification depth (issue 4): batched and continuous-time runs, energy, terms. ---

# The compiled model's type, for annotations outside the engines.
Model = mujoco.MjModel


def simulate_batch(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    ctrl: FloatArray,
    *,
    dt: float,
    integrators: Sequence[str],
    nthread: int = 2,
) -> tuple[Rollout, ...]:
    """Several held-control runs of one length in one `mujoco.rollout` call.

    `rollout` takes a sequence of models with the same size signature, so the runs may
    differ in integrator; each is a copy of `model` with `dt` and its integrator set.
    As in :func:`simulate`, each control row is held over its whole step.

    Args:
        model: The compiled arm.
        qpos0: Initial joint angles [rad], shape (2,).
        qvel0: Initial joint rates [rad/s], shape (2,).
        ctrl: Motor controls [N*m], shape (b, n, 2); ctrl[i, k] acts on step k of run i.
        dt: Timestep in [s], shared by the runs.
        integrators: One of "euler", "implicitfast", "rk4" per run, length b.
        nthread: Threads of the rollout (one MjData each).

    Returns:
        One Rollout per run; each carries the warnings of the whole batch (MuJoCo counts
        them per thread, not per run).
    """
    if ctrl.ndim != 3 or ctrl.shape[0] != len(integrators) or ctrl.shape[2] != model.nu:
        raise ValueError(
            f"ctrl must have shape ({len(integrators)}, n, {model.nu}), got {ctrl.shape}"
        )
    models = [_run_model(model, dt=dt, integrator=name) for name in integrators]
    datas = [mujoco.MjData(models[0]) for _ in range(max(1, min(nthread, len(models))))]
    initial = _initial_state(models[0], qpos0, qvel0, data=datas[0])
    with warning_texts() as texts:
        state, _ = mj_rollout.rollout(models, datas, np.tile(initial, (len(models), 1)), ctrl)
    found = tuple(dict.fromkeys(w for d in datas for w in warnings(d, texts)))
    runs = []
    for run_model, run_state in zip(models, state, strict=True):
        states = np.concatenate([initial[None], run_state])
        t, qpos, qvel = _split_state(run_model, states)
        site = site_positions(run_model, qpos, data=datas[0])
        runs.append(Rollout(t=t, qpos=qpos, qvel=qvel, site=site, warnings=found))
    return tuple(runs)


def simulate_stage_torques(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    tau_start: FloatArray,
    tau_mid: FloatArray,
    tau_end: FloatArray,
    *,
    dt: float,
) -> Rollout:
    """MuJoCo's RK4 with the torque of each stage's own time, set by `mjcb_control`.

    MuJoCo calls the control callback at the four RK4 stages of a step [t, t + dt] with
    `d.time` = t, t + dt/2, t + dt/2, t + dt. The callback is told the current step, so
    a stage at t + dt takes the step's own (left-sided) torque even where t + dt is a
    switch time that the next step's first stage sees from the right. The callback is
    cleared afterwards, also on error: it would stay installed, inside `rollout` too.

    Args:
        model: The compiled arm; a copy runs with RK4 and `dt`.
        qpos0, qvel0: Initial state [rad], [rad/s], shape (2,).
        tau_start: Torque at each step's start t_k, right-sided [N*m], shape (n, 2).
        tau_mid: Torque at t_k + dt/2 [N*m], shape (n, 2).
        tau_end: Torque at t_k + dt, left-sided [N*m], shape (n, 2).
        dt: Timestep in [s].
    """
    n = len(tau_start)
    if not (tau_start.shape == tau_mid.shape == tau_end.shape == (n, model.nu)):
        raise ValueError(
            f"stage torques must share shape (n, {model.nu}); got {tau_start.shape}, "
            f"{tau_mid.shape}, {tau_end.shape}"
        )
    run_model = _run_model(model, dt=dt, integrator="rk4")
    data = mujoco.MjData(run_model)
    data.qpos[:] = qpos0
    data.qvel[:] = qvel0
    stages = (tau_start, tau_mid, tau_end)
    k, t_k = 0, 0.0  # the current step and its start time, read by the callback

    def control(_m: mujoco.MjModel, d: mujoco.MjData) -> None:
        # 0, 1 or 2 half steps into the current step.
        half_steps = round((d.time - t_k) / (0.5 * dt))
        if half_steps not in (0, 1, 2):
            raise RuntimeError(f"mjcb_control called at t = {d.time} outside step {k}")
        d.ctrl[:] = stages[half_steps][k]

    qpos = np.empty((n + 1, run_model.nq))
    qvel = np.empty((n + 1, run_model.nv))
    t = np.empty(n + 1)
    qpos[0], qvel[0], t[0] = data.qpos, data.qvel, data.time
    mujoco.set_mjcb_control(control)
    try:
        with warning_texts() as texts:
            for k in range(n):  # the callback reads k and t_k
                t_k = data.time
                mujoco.mj_step(run_model, data)
                qpos[k + 1], qvel[k + 1], t[k + 1] = data.qpos, data.qvel, data.time
    finally:
        mujoco.set_mjcb_control(None)
    site = site_positions(run_model, qpos)
    return Rollout(t=t, qpos=qpos, qvel=qvel, site=site, warnings=warnings(data, texts))


class ForwardDynamics:
    """qacc = f(q, qd, tau) by `mj_forward`: the right-hand side of a harness integrator.

    Each call sets qpos, qvel and ctrl on a private MjData and runs `mj_forward`; the
    result is MuJoCo's joint acceleration, constraints and passive forces included.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self._model = model
        self._data = mujoco.MjData(model)
        # Views of the data's arrays, taken once: each call is on the harness's hot path.
        self._qpos, self._qvel = self._data.qpos, self._data.qvel
        self._ctrl, self._qacc = self._data.ctrl, self._data.qacc

    def __call__(self, q: FloatArray, qd: FloatArray, tau: FloatArray) -> FloatArray:
        """Joint acceleration [rad/s^2], shape (2,), at q [rad], qd [rad/s], tau [N*m]."""
        self._qpos[:] = q
        self._qvel[:] = qd
        self._ctrl[:] = tau
        mujoco.mj_forward(self._model, self._data)
        return self._qacc.copy()

    def warnings(self) -> tuple[str, ...]:
        """MuJoCo warnings counted over all calls so far."""
        return warnings(self._data)


def energies(model: mujoco.MjModel, qpos: FloatArray, qvel: FloatArray) -> FloatArray:
    """MuJoCo's own potential and kinetic energy of each state (flag `mjENBL_ENERGY`).

    Computed by `mj_forward` on each recorded state: after an RK4 step `data.energy`
    belongs to the last stage, not to the new state.

    Args:
        model: The compiled arm (a copy gets the energy flag).
        qpos, qvel: States [rad], [rad/s], shape (n, 2).

    Returns:
        (potential, kinetic) per state in [J], shape (n, 2).
    """
    _same_shape(qpos=qpos, qvel=qvel)
    energy_model = copy.copy(model)
    energy_model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(energy_model)
    out = np.empty((len(qpos), 2))
    for k in range(len(qpos)):
        data.qpos[:] = qpos[k]
        data.qvel[:] = qvel[k]
        mujoco.mj_forward(energy_model, data)
        out[k] = data.energy
    return out


def dynamics_terms(
    model: mujoco.MjModel, q: FloatArray, qd: FloatArray
) -> tuple[DynamicsTerms, FloatArray]:
    """MuJoCo's mass matrix, velocity terms, gravity and passive forces, state by state.

    tau = M(q) qdd + c(q, qd) + G(q) (+ the passive forces MuJoCo adds on its own side):
    M is `mj_fullM` of `qM`; G is `qfrc_bias` at zero velocity; c is `qfrc_bias` at qd
    with gravity switched off (`mjDSBL_GRAVITY`); passive is `qfrc_passive` at (q, qd).

    Args:
        model: The compiled arm.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, 2).

    Returns:
        (terms, passive): M [kg*m^2] (n, 2, 2), c and G [N*m] (n, 2); passive [N*m] (n, 2).
    """
    n = _same_shape(q=q, qd=qd)
    no_gravity = copy.copy(model)
    no_gravity.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_GRAVITY
    data, data0 = mujoco.MjData(model), mujoco.MjData(no_gravity)
    mass = np.empty((n, model.nv, model.nv))
    velocity, gravity, passive = (np.empty((n, model.nv)) for _ in range(3))
    for k in range(n):
        data.qpos[:] = q[k]
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        gravity[k] = data.qfrc_bias
        mujoco.mj_fullM(model, data, mass[k])
        data.qvel[:] = qd[k]
        mujoco.mj_forward(model, data)
        passive[k] = data.qfrc_passive
        data0.qpos[:] = q[k]
        data0.qvel[:] = qd[k]
        mujoco.mj_forward(no_gravity, data0)
        velocity[k] = data0.qfrc_bias
    return DynamicsTerms(mass=mass, velocity=velocity, gravity=gravity), passive


def round_trip(model: mujoco.MjModel, q: FloatArray, qd: FloatArray, tau: FloatArray) -> RoundTrip:
    """`mj_forward` with ctrl = tau, then `mj_inverse` of the resulting `qacc`.

    Args:
        model: The compiled arm.
        q, qd: Joint positions [rad] and velocities [rad/s], shape (n, 2).
        tau: Motor controls [N*m], shape (n, 2).
    """
    n = _same_shape(q=q, qd=qd, tau=tau)
    data = mujoco.MjData(model)
    qacc, actuator, inverse = (np.empty((n, model.nv)) for _ in range(3))
    for k in range(n):
        data.qpos[:] = q[k]
        data.qvel[:] = qd[k]
        data.ctrl[:] = tau[k]
        mujoco.mj_forward(model, data)
        qacc[k] = data.qacc
        actuator[k] = data.qfrc_actuator
        # mj_inverse reads qacc, which mj_forward has just left in data.
        mujoco.mj_inverse(model, data)
        inverse[k] = data.qfrc_inverse
    return RoundTrip(qacc=qacc, qfrc_actuator=actuator, qfrc_inverse=inverse)


def _run_model(model: mujoco.MjModel, *, dt: float, integrator: str) -> mujoco.MjModel:
    """`model` with timestep `dt` and `integrator`: itself if it has them, else a copy.

    A copy costs ~0.4 ms; the shipped model already has Example 3A's dt and RK4. Callers
    must not modify the result, which may be the caller's own model.
    """
    if model.opt.timestep == dt and model.opt.integrator == INTEGRATORS[integrator]:
        return model
    run_model = copy.copy(model)
    run_model.opt.timestep = dt
    run_model.opt.integrator = INTEGRATORS[integrator]
    return run_model


def _initial_state(
    model: mujoco.MjModel,
    qpos0: FloatArray,
    qvel0: FloatArray,
    *,
    data: mujoco.MjData | None = None,
) -> FloatArray:
    """The `_STATE_SPEC` state at qpos0, qvel0, set in `data` (a new MjData when None)."""
    data = mujoco.MjData(model) if data is None else data
    data.qpos[:] = qpos0
    data.qvel[:] = qvel0
    initial = np.empty(mujoco.mj_stateSize(model, _STATE_SPEC))
    mujoco.mj_getState(model, data, initial, _STATE_SPEC)
    return initial


def _split_state(model: mujoco.MjModel, states: FloatArray) -> tuple[FloatArray, ...]:
    """(t, qpos, qvel) from rows of `_STATE_SPEC` states."""
    nq, nv = model.nq, model.nv
    return states[:, 0], states[:, 1 : 1 + nq], states[:, 1 + nq : 1 + nq + nv]
