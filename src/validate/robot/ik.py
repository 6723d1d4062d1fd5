"""Exact inverse kinematics of a robot's frame along a straight line, with a stated
redundancy resolution, so that q, q' and q'' are the derivatives of one trajectory.

The equations follow the joints that move the frame (its chain, base first):

* 6 or more: the pose, position and orientation (6 equations);
* 3 to 5: the position (3 equations);
* 2: the position in the plane the two joints move it in (2 equations; the plane is
  spanned by the position Jacobian's two left singular vectors at the start).

The first m joints of the chain solve them (m equations, so the Jacobian J_a is square);
every other joint is locked at its start value (zero rate and acceleration), unless the
caller names the active joints. At each sample Newton's method solves the position
equations to round-off from the previous sample's solution, then

    q'  = J_a^-1 [v; 0],       q'' = J_a^-1 ([a; 0] - drift(q, q')),

with drift Pinocchio's classical frame acceleration at q'' = 0 (the orientation is held,
so its rate and acceleration are zero). The distance from a singularity is the smallest
singular value of J_a with its linear rows divided by the robot's reach: dimensionless,
the same at every length scale.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from validate.arrays import BoolArray, FloatArray, IntArray
from validate.engines import pinocchio_robot
from validate.engines.pinocchio_robot import Robot
from validate.errors import ValidateError
from validate.task.line import CartesianLine

# Newton stops when the pose error is this many ulps of the frame's scale (the reach):
# below it a step changes the joint angles by round-off only. Quadratic convergence gets
# there in 2-4 iterations from the previous sample; MAX_ITERATIONS is a guard.
NEWTON_ULPS = 64.0
MAX_ITERATIONS = 30
_EPS = float(np.finfo(float).eps)


class FrameNotMovedError(ValidateError):
    """A joint of the redundancy resolution cannot move the frame in any configuration."""


@dataclass(frozen=True)
class Redundancy:
    """How the frame's motion is resolved into joint motion.

    Attributes:
        equations: "pose" (6), "position" (3) or "plane" (2).
        active: The joints that solve them, one per equation.
        locked: Every other joint, held at its start value.
        plane: For "plane", the plane's two unit axes (rows), shape (2, 3); else None.
    """

    equations: str
    active: tuple[str, ...]
    locked: tuple[str, ...]
    plane: FloatArray | None = None

    @property
    def size(self) -> int:
        return len(self.active)


@dataclass(frozen=True)
class Motion:
    """The joint trajectory of the line at sample times, full robot (velocity order).

    Attributes:
        t: Times [s], shape (n,).
        theta, omega, alpha: Joint angles [rad], rates [rad/s], accelerations [rad/s^2]
            (or [m], [m/s], [m/s^2] for slides), shape (n, nv).
        sigma_min: Smallest singular value of the scaled J_a, shape (n,).
        residual: What Newton left of the pose error [m, with rad times the reach], (n,).
    """

    t: FloatArray
    theta: FloatArray
    omega: FloatArray
    alpha: FloatArray
    sigma_min: FloatArray
    residual: FloatArray


# A given move may leave a 2-joint arm's plane by this share of its length (the plane of
# a URDF whose axes are written to a few digits is tilted by round-off of them): it is
# projected onto the plane, and said; a larger part out of the plane is refused.
OFF_PLANE_SHARE = 0.01
# The default move's direction: the first of +z, +x, +y whose projection on a 2-joint
# arm's plane keeps at least this much of it (cos 60 deg).
IN_PLANE_SHARE = 0.5


def planned_move(redundancy: Redundancy, move: Sequence[float] | None, length: float) -> FloatArray:
    """The displacement [m], shape (3,): `move`, or `length` along +z; for a 2-joint arm
    (`redundancy.plane`) projected on the plane its joints move the frame in, the default
    along the first of +z, +x, +y that lies well within it.

    Raises:
        ValidateError: `move` leaves the plane by more than OFF_PLANE_SHARE of its length.
    """
    plane = redundancy.plane
    if plane is None:
        return np.array(move if move is not None else (0.0, 0.0, length), dtype=float)
    if move is not None:
        given = np.array(move, dtype=float)
        projected = plane.T @ (plane @ given)
        off = float(np.linalg.norm(given - projected))
        if off > OFF_PLANE_SHARE * float(np.linalg.norm(given)):
            normal = np.cross(plane[0], plane[1])
            raise ValidateError(
                f"the move leaves the plane joints {' and '.join(redundancy.active)} move the "
                f"frame in by {off:.3g} m (the plane's normal is {_vector(normal)}): give a "
                f"move in it, e.g. --move {' '.join(f'{x:.4g}' for x in projected)}"
            )
        return projected
    for axis in np.eye(3)[[2, 0, 1]]:
        projected = plane.T @ (plane @ axis)
        if np.linalg.norm(projected) >= IN_PLANE_SHARE:
            return length * projected / np.linalg.norm(projected)
    raise AssertionError("a plane keeps at least 1/sqrt(3) of one of three orthogonal axes")


def _vector(x: FloatArray) -> str:
    return "(" + ", ".join(f"{v:.3g}" for v in x) + ")"


def resolve(robot: Robot, theta0: FloatArray, *, active: Sequence[str] | None = None) -> Redundancy:
    """The redundancy resolution of `robot`'s frame from start angles `theta0`.

    Raises:
        ValidateError: fewer than two joints move the frame, or `active` names a joint
            not on its chain or the wrong number of joints.
    """
    chain = robot.chain
    n = len(chain)
    if n < 2:
        raise ValidateError(
            f"only {n} joint moves frame {robot.frame!r}: a straight line needs at least 2"
        )
    m = 6 if n >= 6 else 3 if n >= 3 else 2
    equations = {6: "pose", 3: "position", 2: "plane"}[m]
    if active is None:
        chosen = chain[:m]
    else:
        chosen = tuple(active)
        off = [j for j in chosen if j not in chain]
        if off:
            raise ValidateError(
                f"joint {off[0]!r} does not move frame {robot.frame!r}; its chain is "
                f"{', '.join(chain)}"
            )
        if len(chosen) != m or len(set(chosen)) != m:
            raise ValidateError(
                f"the {equations} of frame {robot.frame!r} takes {m} distinct active joints, "
                f"got {len(chosen)}: name {m} of {', '.join(chain)}"
            )
    locked = tuple(j for j in robot.names if j not in chosen)
    plane = None
    if m < 6:
        data = robot.model.createData()
        cols = [robot.names.index(j) for j in chosen]
        jac = pinocchio_robot.jacobian(robot, data, theta0)[:3, cols]
        # A joint whose axis passes through the frame's origin cannot move it (its linear
        # column, axis x (p - anchor), is zero in every configuration for the chain's last).
        size = np.linalg.norm(jac, axis=0)
        idle = [
            j for j, x in zip(chosen, size, strict=True) if x <= NEWTON_ULPS * _EPS * size.max()
        ]
        if idle:
            raise FrameNotMovedError(
                f"frame {robot.frame!r} lies on the axis of joint {idle[0]!r}, which then "
                f"cannot move it: the {equations} needs {m} joints that do; give --frame a "
                "frame away from that axis, or --active other joints"
            )
        if m == 2:
            plane = np.linalg.svd(jac)[0][:, :2].T
    return Redundancy(equations, chosen, locked, plane)


def solve(
    robot: Robot,
    line: CartesianLine,
    redundancy: Redundancy,
    theta0: FloatArray,
    t: FloatArray,
    *,
    side: FloatArray | float = 1.0,
    reach: float,
    singular_values: bool | BoolArray = True,
) -> Motion:
    """The motion of `line` at times `t` (any order), from start angles `theta0`.

    Args:
        robot: The URDF's model and frame.
        line: The commanded motion; its start must be the frame's origin at `theta0`.
        redundancy: From :func:`resolve`.
        theta0: Start angles, shape (nv,).
        t: Sample times [s], shape (n,).
        side: At a switch time, which side's acceleration (see :mod:`validate.task.path`).
        reach: The robot's length scale [m], for sigma_min and Newton's stopping rule.
        singular_values: Whether to compute sigma_min, at every sample or where the mask
            (shape (n,)) is True (NaN where not: an SVD a sample is a tenth of its cost).

    Raises:
        ValidateError: Newton does not converge at a sample (the line runs into a
            singularity or out of the workspace), naming the time.
    """
    t = np.asarray(t, dtype=float)
    samples = line.sample(t, side)
    data = robot.model.createData()
    cols = np.array([robot.names.index(j) for j in redundancy.active])
    _, rotation0 = pinocchio_robot.pose(robot, data, theta0)
    n, nv = len(t), robot.nv
    theta, omega, alpha = np.tile(theta0, (n, 1)), np.zeros((n, nv)), np.zeros((n, nv))
    sigma, residual = np.full(n, np.nan), np.empty(n)
    stop = NEWTON_ULPS * _EPS * max(reach, line.position_scale)
    current = np.array(theta0, dtype=float)
    wanted = np.broadcast_to(np.asarray(singular_values, dtype=bool), (n,))
    previous: tuple[float, FloatArray, FloatArray] | None = None
    for k in np.argsort(t, kind="stable"):
        if previous is not None:
            # The previous sample's Taylor step: Newton then starts within O(dt^3).
            h, rate, acc = t[k] - previous[0], previous[1], previous[2]
            current = current + h * rate + 0.5 * h * h * acc
        current, residual[k], full = _newton(
            robot, data, redundancy, cols, current, samples.p[k], rotation0, reach, stop
        )
        if not residual[k] <= stop:
            raise ValidateError(
                f"the inverse kinematics of frame {robot.frame!r} does not converge at "
                f"t = {t[k]:.4g} s (pose error {residual[k]:.2g} after {MAX_ITERATIONS} "
                "Newton steps): the line runs into a singularity or out of reach; choose "
                "another --q0 or a shorter --move"
            )
        jac = _rows(redundancy, full)[:, cols]
        # One inverse serves both solves (q' and q''): J_a is square and, feasibility
        # holds, well away from singular (sigma_min >= 0.01 scaled).
        inverse = _inverse(jac, robot, t[k])
        theta[k] = current
        omega[k, cols] = inverse @ _rows(redundancy, _twist(samples.v[k]))
        bias = _rows(redundancy, pinocchio_robot.drift(robot, data, current, omega[k]))
        alpha[k, cols] = inverse @ (_rows(redundancy, _twist(samples.a[k])) - bias)
        previous = (float(t[k]), omega[k], alpha[k])
        if wanted[k]:
            sigma[k] = np.linalg.svd(_scaled(redundancy, jac, reach), compute_uv=False)[-1]
    return Motion(t, theta, omega, alpha, sigma, residual)


def _newton(
    robot: Robot,
    data: object,
    redundancy: Redundancy,
    cols: IntArray,
    theta: FloatArray,
    target: FloatArray,
    rotation0: FloatArray,
    reach: float,
    stop: float,
) -> tuple[FloatArray, float, FloatArray]:
    """Newton on the pose equations from `theta`: (the solution, its error's size, the
    frame's full Jacobian (6, nv) there)."""
    theta = np.array(theta, dtype=float)
    size = np.inf
    for _ in range(MAX_ITERATIONS):
        # One call: the Jacobian's kinematics place the frame too.
        position, rotation, full = pinocchio_robot.pose_and_jacobian(robot, data, theta)
        # The rotation that takes the frame back to its start orientation, world axes.
        error = np.concatenate([target - position, pinocchio_robot.log3(rotation0 @ rotation.T)])
        e = _rows(redundancy, error)
        size = float(np.linalg.norm(_in_metres(redundancy, e, reach)))
        if size <= stop:
            break
        try:
            theta[cols] += np.linalg.solve(_rows(redundancy, full)[:, cols], e)
        except np.linalg.LinAlgError:
            return theta, np.inf, full  # a singular Jacobian: reported as no convergence
    return theta, size, full


def _inverse(jac: FloatArray, robot: Robot, t: float) -> FloatArray:
    try:
        return np.linalg.inv(jac)
    except np.linalg.LinAlgError:
        raise ValidateError(
            f"the Jacobian of frame {robot.frame!r} is singular at t = {t:.4g} s: the line "
            "passes through a singularity; choose another --q0 or --move"
        ) from None


def _twist(linear: FloatArray) -> FloatArray:
    """[linear; 0]: the orientation is held."""
    return np.concatenate([linear, np.zeros(3)])


def _rows(redundancy: Redundancy, six: FloatArray) -> FloatArray:
    """The equations' rows of a 6-vector or a (6, k) matrix."""
    if redundancy.equations == "pose":
        return six
    if redundancy.equations == "position":
        return six[:3]
    assert redundancy.plane is not None
    return redundancy.plane @ six[:3]


def _in_metres(redundancy: Redundancy, e: FloatArray, reach: float) -> FloatArray:
    """The pose error in metres: its angular rows times the reach."""
    if redundancy.equations != "pose":
        return e
    out = np.array(e, dtype=float)
    out[3:] *= reach
    return out


def _scaled(redundancy: Redundancy, jac: FloatArray, reach: float) -> FloatArray:
    """J_a with its linear rows divided by the reach: dimensionless."""
    out = np.array(jac, dtype=float)
    linear = 3 if redundancy.equations == "pose" else len(out)
    out[:linear] /= reach
    return out
