"""`track`'s checks: the torques three ways, the frame's tracking and its solution
verification, and the energy balance, for a robot of any number of joints. The
verification and the energy balance are the book's arm's own functions
(:mod:`validate.checks.verification`, :mod:`validate.checks.energy`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from validate.arrays import FloatArray, IntArray
from validate.checks import conditioning, energy, precision, tolerances, verification
from validate.checks.check import Check, CheckId, Tolerance, make_check
from validate.checks.tracking import float32_floor_note, judged
from validate.checks.verification import Refinement
from validate.engines import mujoco_model, mujoco_robot, pinocchio_robot
from validate.engines.engine import DEFAULT, Engine
from validate.engines.runs import Rollout
from validate.robot import ik
from validate.task import plan
from validate.task.line import CartesianLine
from validate.task.track import Track

# Whose dynamics the torques come from, named when an error does not vanish as dt -> 0.
URDF = "the URDF's (Pinocchio's reading of it gave the torques)"
# The largest dt * lambda (lambda the fastest decay rate of the joint damping, M^-1 D) at
# which rk4's observed order on a damped mode can be read: its amplification factor
# R(-z) = 1 - z + z^2/2 - z^3/6 + z^4/24 departs from exp(-z) by a leading error whose
# next term is about z/6 of it, 8 % at z = 0.5, which moves the observed order by about
# 0.1, within the order check's 0.15; above it a failing order is named as the damping's.
ASYMPTOTIC_DAMPING = 0.5
# The solution verification's reruns, at dt/2 and dt/4 (the book's arm's too).
RERUNS = (2, plan.FINEST_RERUN)


@dataclass(frozen=True)
class ThreeWays:
    """The torques of the plan's states by three computations [N*m], shape (n, nv).

    Pinocchio's two carry the URDF's joint damping D q' (which neither algorithm has a
    term for; :func:`validate.engines.pinocchio_robot.with_damping`); MuJoCo's its own.

    Attributes:
        rnea: Pinocchio's RNEA on the URDF + D q', in the URDF's joint order.
        crba: Pinocchio's CRBA q'' + nonLinearEffects + D q', in the URDF's joint order.
        inverse: The engine's inverse dynamics (MuJoCo C's `mj_inverse` or MuJoCo Warp's
            `mjw.inverse`) on the simulated model, in MuJoCo's order.
    """

    rnea: FloatArray
    crba: FloatArray
    inverse: mujoco_model.Inverse


def three_ways(
    robot: pinocchio_robot.Robot,
    sim: mujoco_robot.Simulated,
    perm: IntArray,
    states: ik.Motion,
    engine: Engine = DEFAULT,
) -> ThreeWays:
    """Each computation once, on the plan's states (the checks and the page read them)."""
    q, v, a = states.theta, states.omega, states.alpha
    return ThreeWays(
        rnea=pinocchio_robot.with_damping(robot, pinocchio_robot.rnea(robot, q, v, a), v),
        crba=pinocchio_robot.with_damping(robot, pinocchio_robot.crba_nle(robot, q, v, a), v),
        inverse=engine.inverse(sim.model, q[:, perm], v[:, perm], a[:, perm]),
    )


def torques(
    robot: pinocchio_robot.Robot,
    found: ThreeWays,
    perm: IntArray,
    *,
    two_files: bool,
    explained_by: tuple[str, ...] = (),
    engine: Engine = DEFAULT,
) -> list[Check]:
    """RNEA against CRBA q'' + NLE (one model) and against mj_inverse (the simulated one).

    `explained_by` are the effects the parity's attribution found MuJoCo applies and RNEA
    lacks (contacts, damping, ...): named on a failing mj_inverse row as the likely cause.
    """
    rnea, crba, inverse = found.rnea, found.crba, found.inverse
    scale = float(np.abs(rnea).max())
    same = tolerances.torque_tolerance(scale)
    across = tolerances.crosscheck_tolerance(
        tolerances.CROSSCHECK_ATOL,
        tolerances.CROSSCHECK_RTOL_WRITTEN if two_files else tolerances.CROSSCHECK_RTOL,
        scale,
        two_files=two_files,
    )
    across = _with_engine(across, engine, scale)
    n = len(rnea)
    gap_crba = np.abs(crba - rnea)
    gap_mj = np.abs(inverse.tau - rnea[:, perm])
    worst = robot.names[int(perm[int(np.argmax(gap_mj.max(axis=0)))])]
    mj_detail = f"over {n} states, largest at joint {worst}"
    if gap_mj.max() > across.value and explained_by:
        mj_detail += (
            f"; MuJoCo applies what RNEA has no term for: {', '.join(explained_by)} (the "
            "parity's attribution); switch them off in the simulated model or add them to "
            "the torques"
        )
    if inverse.contact_states:
        mj_detail += f"; {inverse.contact_states} of {n} states have a contact"
    return [
        make_check(
            CheckId.TRACK_TORQUE_CRBA,
            float(gap_crba.max()),
            same,
            meaning="Pinocchio's RNEA and CRBA q'' + nonLinearEffects give the same "
            "torques on the plan's states (two algorithms, one model)",
            detail=f"over {n} states; largest torque {scale:.4g} N*m",
        ),
        make_check(
            CheckId.TRACK_TORQUE_MJ_INVERSE,
            float(gap_mj.max()),
            across,
            meaning=f"{engine.label}'s {engine.inverse_name} on the simulated model gives "
            "RNEA's torques on the plan's states",
            detail=mj_detail,
        ),
    ]


def _with_engine(across: Tolerance, engine: Engine, scale: float) -> Tolerance:
    """The bound on the engine's inverse dynamics against RNEA: the files' own bound
    `across` on float64; on a float32 engine plus float32's arithmetic on torques of
    `scale` (:func:`validate.checks.precision.torque_tolerance`; the two errors add)."""
    if not engine.float32:
        return across
    own = precision.torque_tolerance(engine, scale)
    return Tolerance(across.value + own.value, across.unit, f"{across.reason}; plus {own.reason}")


def tracking(
    norm: FloatArray,
    angle: FloatArray,
    refinements: tuple[Refinement, Refinement],
    tol: Tolerance,
    reach: float,
    t: FloatArray,
    task: Track,
    line: CartesianLine,
    *,
    scale: float,
    growth: float,
    allowance: float = 0.0,
    engine: Engine = DEFAULT,
) -> list[Check]:
    """The frame's position and orientation against their tolerances, and the position
    error's solution verification; a failing one names the dt that meets it (the book's
    arm's :func:`validate.checks.conditioning.dt_advice_for`, by its own observed order)
    unless its error does not vanish as dt -> 0.

    Args:
        refinements: The solution verification of the position and of the orientation.
        scale, growth: X of the position floor [m] and the task's open-loop growth.
        allowance: The frame's drift [m] two files alike within their written precision
            cause (:func:`validate.checks.verification.vanishes_check`; 0: one model).
        engine: What ran: on a float32 engine an error that stops shrinking with dt at
            float32's floor is named as that floor, in the rows' details.
    """
    r, turn = refinements
    angle_tol = Tolerance(
        tol.value / reach,
        "rad",
        f"the position tolerance over the reach ({tol.value:.3g} m / "
        f"{reach:.4g} m): a turn that moves a point at the reach by as much",
    )
    steps = RERUNS[-1] * (len(t) - 1)
    vanishes = verification.vanishes_check(
        CheckId.TRACKING_VANISHES, r, reference=URDF, allowance=allowance
    )
    order = verification.order_check(CheckId.TRACKING_ORDER, r)
    floors = [precision.floor_reached(engine, x, scale=scale / lever, steps=steps)
              for x, lever in ((r, 1.0), (turn, reach))]  # fmt: skip
    if floors[0] is not None:
        note = float32_floor_note(r, floors[0])
        order = dataclasses.replace(order, detail=order.detail + note)
        vanishes = dataclasses.replace(vanishes, detail=vanishes.detail + note)
    said = ["", ""]
    if engine.float32:
        # Fixed before the run, by the precision the engine reports and the task alone.
        own = precision.state_floor(engine, scale, len(t) - 1)
        said[0] = (
            f"; {engine.label} is float32: its round-off floor on this task is about "
            f"sqrt(N) u X = {own:.2g} m (N = {len(t) - 1} steps, u = 2^-24, X = {scale:.3g} m)"
        )
        said[1] = f"{said[0]}, {own / reach:.2g} rad over the reach"
    turn_vanishes = verification.vanishes_check(CheckId.TRACKING_VANISHES, turn).passed

    def row(error: FloatArray, ref: Refinement, tl: Tolerance, k: int, v: bool) -> dict:
        """The row by the book's arm's rule; a turn's advised dt floors in rad (lever)."""
        lever = (1.0, reach)[k]
        worst = int(np.nanargmax(error)) if np.isfinite(error).any() else 0
        return judged(
            float(np.max(error)), float(t[worst]), ref, tl, vanishing=v, floor=floors[k],
            integrator=task.integrator, dt=task.dt, engine=engine.label, said=said[k],
            advise=lambda needed: conditioning.dt_advice_for(
                line, task.integrator, needed, tl.value, scale=scale / lever, growth=growth,
                unit=tl.unit,
            ),
        )  # fmt: skip

    position = row(norm, r, tol, 0, vanishes.passed)
    turned = row(angle, turn, angle_tol, 1, turn_vanishes)
    return [
        make_check(
            CheckId.TRACKING,
            float(norm.max()),
            tol,
            meaning="MuJoCo, driven open loop by RNEA's torques, keeps the frame on the "
            "commanded point of the straight line",
            **position,
        ),
        make_check(
            CheckId.TRACKING_ORIENTATION,
            float(np.nanmax(angle)),
            angle_tol,
            meaning="the frame keeps its planned orientation (the start's, held, when the "
            "inverse kinematics solves the pose)",
            **turned,
        ),
        order,
        vanishes,
    ]


def damping_cause(
    checks: list[Check], rate: float, task: Track, line: CartesianLine
) -> list[Check]:
    """`checks` with a failing order row's cause and rerun naming the joint damping when
    rk4 ran its fastest damped mode (decay rate `rate` [1/s], :func:`validate.engines.
    mujoco_robot.damping_rate`) outside its asymptotic range (dt * rate above
    ASYMPTOTIC_DAMPING), and the dt that brings it in, where the harness accepts it."""
    z = task.dt * rate
    if task.integrator != "rk4" or not z > ASYMPTOTIC_DAMPING:
        return checks
    advised = plan.suggest_dt(ASYMPTOTIC_DAMPING / rate, (task.duration, *line.switch_times))
    rerun = "" if plan.refusal(line, advised) else f"--dt {advised:g}"
    cause = (
        f"the joint damping: its fastest mode decays at {rate:.3g} 1/s, so dt x rate = {z:.2g}, "
        f"above the {ASYMPTOTIC_DAMPING:g} within which rk4's order on it can be read"
        + (f"; {rerun} brings it in" if rerun else "; no accepted dt brings it in")
    )
    orders = (CheckId.TRACKING_ORDER, CheckId.ENERGY_ORDER)
    return [
        dataclasses.replace(c, cause=cause, rerun=rerun)
        if c.name in orders and not c.passed and not c.cause
        else c
        for c in checks
    ]


def energy_balance(
    sim: mujoco_robot.Simulated,
    robot: pinocchio_robot.Robot,
    perm: IntArray,
    runs: list[Rollout],
    ctrls: list[FloatArray],
    dt: float,
    integrator: str,
    *,
    alike: bool = False,
    engine: Engine = DEFAULT,
) -> list[Check]:
    """The work of the held torques (less the dampers') against MuJoCo's energy and
    Pinocchio's energy of the URDF, at dt, dt/2 and dt/4.

    Args:
        alike: The simulated file is another than the URDF, and the parity found them
            alike within written precision: Pinocchio's residual may then keep their
            energies' difference, max |dE(t) - dE(0)| on the finest run's states.
        engine: What ran (its precision picks the energy's floor).
    """
    inverse_perm = np.argsort(perm)  # MuJoCo's order -> the URDF's

    def of(run: Rollout, ctrl: FloatArray, every: int) -> energy.EnergyBalance:
        ctrl = ctrl[:, perm]
        lost = mujoco_robot.dissipated(sim.model, run.qpos, run.qvel, ctrl, dt=dt / every)
        qpos, qvel = run.qpos[::every], run.qvel[::every]
        reference = pinocchio_robot.energies(robot, qpos[:, inverse_perm], qvel[:, inverse_perm])
        return energy.EnergyBalance.of_run(
            run.t,
            run.qpos,
            ctrl,
            mujoco_energy=mujoco_model.energies(sim.model, qpos, qvel),
            reference_energy=reference,
            every=every,
            dissipated=lost,
        )

    balances = [of(r, c, k) for r, c, k in zip(runs, ctrls, (1, *RERUNS), strict=True)]
    e = balances[0].mujoco_kinetic + np.abs(balances[0].mujoco_potential)
    result = energy.refined(
        balances[0],
        balances[1:],
        dts=(dt, dt / RERUNS[0], dt / RERUNS[1]),
        integrator=integrator,
        energy_scale=float(np.nanmax(e)),
        steps=len(ctrls[2]),
        reference=energy.PINOCCHIO,
        float32=engine.float32,
    )
    finest = balances[-1]
    apart = (finest.kinetic + finest.potential) - (finest.mujoco_kinetic + finest.mujoco_potential)
    allowance = float(np.nanmax(np.abs(apart - apart[0]))) if alike else 0.0
    return list(
        energy.checks_of(
            result,
            energy_scale=float(np.nanmax(e)),
            reference=energy.PINOCCHIO,
            allowance=allowance,
            float32=engine.float32,
        )
    )
