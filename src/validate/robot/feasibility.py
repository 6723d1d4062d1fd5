"""Can the robot follow the line? Judged before any simulation, from the URDF's limits
and the inverse kinematics' motion; a task that cannot is refused with the reason.

Along every planned state: the joint angles within the URDF's position limits, the
rates within its velocity limits, the held torques within its effort limits, and the
scaled Jacobian's smallest singular value sigma_min (:mod:`validate.robot.ik`) above
SIGMA_MIN. The start configuration is the task's, the robot's documented one, or else
the one :func:`choose_start` picks by a fixed rule.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from validate.arrays import FloatArray
from validate.engines import pinocchio_robot
from validate.engines.pinocchio_robot import Robot
from validate.errors import ValidateError
from validate.robot import ik
from validate.robot.ik import Motion, Redundancy
from validate.task import plan
from validate.task.line import CartesianLine

# The smallest sigma_min of the scaled Jacobian the harness runs: within 1 % of a
# singularity the joints move 100 times faster than the frame over the reach, and the
# torques' sensitivity to round-off grows as 1/sigma_min^2; a task that close to one
# tests the inverse kinematics, not the simulator.
SIGMA_MIN = 0.01
# RK4's stability limit on the negative real axis: the real root of its amplification
# factor's |R(z)| = 1, z^3 + 4 z^2 + 12 z + 24 = 0 (z = -2.7853); a damped mode of rate
# lambda is stable only while dt * lambda <= it. MuJoCo's euler and implicitfast take
# damping implicitly and have no such limit.
RK4_REAL_LIMIT = float(-min(r.real for r in np.roots([1.0, 4.0, 12.0, 24.0]) if abs(r.imag) < 1e-9))
# Candidates of the automatic start: seeded, so every run picks the same one.
START_CANDIDATES = 16
START_SEED = 0


@dataclass(frozen=True)
class Feasibility:
    """How far the planned motion stays from each limit (all satisfied, or refused).

    Attributes:
        sigma_min: The smallest sigma_min along the line (dimensionless).
        limit_margin: The smallest distance of a joint from a position limit [rad or m]
            (inf with none stated), and the joint's name.
        effort_share: The largest |held torque| / effort limit (0 with none stated).
        velocity_share: The largest |rate| / velocity limit (0 with none stated).
        peak_torque: The largest |held torque| [N*m].
    """

    sigma_min: float
    limit_margin: float
    limit_joint: str
    effort_share: float
    velocity_share: float
    peak_torque: float


def start(robot: Robot, q0: Sequence[float] | None) -> FloatArray:
    """The start angles: `q0` (refused if of the wrong length or outside the limits)."""
    if q0 is None:
        raise ValidateError(
            f"no start configuration is documented for this robot: give --q0 with "
            f"{robot.nv} values in the order {', '.join(robot.names)}"
        )
    theta = np.array(q0, dtype=float)
    if theta.shape != (robot.nv,):
        raise ValidateError(
            f"q0 has {theta.size} values, the robot has {robot.nv} joints: give them in the "
            f"order {', '.join(robot.names)}"
        )
    lim = pinocchio_robot.limits(robot)
    outside = [
        n
        for n, x, lo, hi in zip(robot.names, theta, lim.lower, lim.upper, strict=True)
        if not lo <= x <= hi
    ]
    if outside:
        k = robot.names.index(outside[0])
        raise ValidateError(
            f"q0 puts joint {outside[0]!r} at {theta[k]:g}, outside its limits "
            f"[{lim.lower[k]:g}, {lim.upper[k]:g}]: choose a start within them"
        )
    return theta


def has_mass(robot: Robot) -> None:
    """Refuses a robot whose joints move no mass (a URDF of kinematics only, with no
    `<inertial>`): torques cannot drive it, and every torque would be 0."""
    moved = sum(float(robot.model.inertias[j].mass) for j in range(1, robot.model.njoints))
    if not moved > 0.0:
        raise ValidateError(
            f"every link the joints of {robot.frame!r}'s robot move is massless in the URDF "
            "(no <inertial>): torques cannot drive it; track needs the links' inertias"
        )


def judge(robot: Robot, states: Motion, ctrl: FloatArray, *, reach: float) -> Feasibility:
    """The motion's distance from every limit; refuses the first one it crosses.

    Args:
        robot: The URDF.
        states: The planned motion on the step grid (with sigma_min).
        ctrl: The held torques of the run [N*m], shape (N, nv).
        reach: For the message only.

    Raises:
        ValidateError: naming the limit, the joint, the time and what to change.
    """
    lim = pinocchio_robot.limits(robot)
    sigma = float(np.nanmin(states.sigma_min))
    if not sigma >= SIGMA_MIN:
        at = int(np.nanargmin(states.sigma_min))
        raise ValidateError(
            f"the line passes within {sigma:.2g} of a singularity at t = {states.t[at]:.3g} s "
            f"(sigma_min of the Jacobian scaled by the {reach:.3g} m reach; the harness runs "
            f"{SIGMA_MIN:g} and above): choose another --q0 or --move"
        )
    below, above = states.theta - lim.lower, lim.upper - states.theta
    margin = np.minimum(below, above)
    k, j = (int(x) for x in np.unravel_index(int(np.argmin(margin)), margin.shape))
    if margin[k, j] < 0:
        raise ValidateError(
            f"joint {robot.names[j]!r} leaves its limits [{lim.lower[j]:g}, {lim.upper[j]:g}] at "
            f"t = {states.t[k]:.3g} s ({states.theta[k, j]:.4g}): choose another --q0 or --move"
        )
    effort = np.abs(ctrl) / lim.effort
    velocity = np.abs(states.omega) / lim.velocity
    for share, what, unit in ((effort, "effort", "torque"), (velocity, "velocity", "rate")):
        if share.max() > 1.0:
            _, jj = np.unravel_index(int(np.argmax(share)), share.shape)
            raise ValidateError(
                f"joint {robot.names[jj]!r} needs {share.max():.3g} times its URDF {what} limit "
                f"({unit}): give the move a longer --duration or a shorter --move"
            )
    return Feasibility(
        sigma_min=sigma,
        limit_margin=float(margin[k, j]),
        limit_joint=robot.names[j],
        effort_share=float(effort.max()),
        velocity_share=float(velocity.max()),
        peak_torque=float(np.abs(ctrl).max()),
    )


def choose_start(
    robot: Robot,
    plan_line: Callable[[FloatArray], tuple[CartesianLine, Redundancy]],
    *,
    reach: float,
) -> FloatArray:
    """A start for a robot with none documented, by a fixed rule (the same every run).

    START_CANDIDATES configurations drawn with seed START_SEED, each joint uniform over
    the middle half of its limits (of [-pi/2, pi/2] without limits); each candidate's
    line (`plan_line`) is solved at 11 times, and the candidate whose line stays inside
    the position and velocity limits with the largest smallest sigma_min is taken.

    Raises:
        ValidateError: no candidate's line is feasible; give --q0.
    """
    lim = pinocchio_robot.limits(robot)
    lo = np.where(np.isfinite(lim.lower), lim.lower, -0.5 * np.pi)
    hi = np.where(np.isfinite(lim.upper), lim.upper, 0.5 * np.pi)
    mid, half = 0.5 * (lo + hi), 0.25 * (hi - lo)
    rng = np.random.default_rng(START_SEED)
    best, best_sigma = None, -np.inf
    why = {"outside the position limits": 0, "over a velocity limit": 0, "near a singularity": 0}
    for _ in range(START_CANDIDATES):
        theta0 = rng.uniform(mid - half, mid + half)
        try:
            line, redundancy = plan_line(theta0)
            t = np.linspace(0.0, line.duration, 11)
            motion = ik.solve(robot, line, redundancy, theta0, t, reach=reach)
        except ik.FrameNotMovedError:
            raise  # the frame, not the start: no candidate can help
        except ValidateError:
            why["near a singularity"] += 1
            continue
        sigma = float(np.min(motion.sigma_min))
        if not np.all((motion.theta >= lim.lower) & (motion.theta <= lim.upper)):
            why["outside the position limits"] += 1
        elif not np.all(np.abs(motion.omega) <= lim.velocity):
            why["over a velocity limit"] += 1
        elif sigma < SIGMA_MIN:
            why["near a singularity"] += 1
        elif sigma > best_sigma:
            best, best_sigma = theta0, sigma
    if best is None:
        said = ", ".join(f"{n} {w}" for w, n in why.items() if n)
        raise ValidateError(
            f"none of {START_CANDIDATES} seeded start configurations moves frame "
            f"{robot.frame!r} along the line ({said}): give --q0 with {robot.nv} values in "
            f"the order {', '.join(robot.names)}, or a longer --duration or shorter --move"
        )
    return best


def stable_step(
    rate: FloatArray, t: FloatArray, *, dt: float, integrator: str, times: Sequence[float]
) -> None:
    """Refuses a run whose explicit integrator is unstable for the model's joint damping:
    rk4 with dt * max rate above RK4_REAL_LIMIT (`rate` from
    :func:`validate.engines.mujoco_robot.damping_rate` at times `t`; `times` the task's
    duration and switch times, which an advised dt must divide).

    Raises:
        ValidateError: naming the rate, the dt it allows, and the two ways out.
    """
    if integrator != "rk4" or not len(rate):
        return
    k = int(np.argmax(rate))
    if dt * rate[k] <= RK4_REAL_LIMIT:
        return
    largest = RK4_REAL_LIMIT / rate[k]
    raise ValidateError(
        f"the joint damping makes the model stiff: M^-1 D reaches {rate[k]:.3g} 1/s (at "
        f"t = {t[k]:.3g} s), and rk4 is stable only for dt <= {largest:.2g} s "
        f"({RK4_REAL_LIMIT:.4g} / rate): use --dt {plan.suggest_dt(largest, times):g}, or "
        "--integrator implicitfast, which takes damping implicitly"
    )
