"""Pinocchio on a robot's URDF for `track`: one frame's pose, Jacobian and drift, the
three torque computations, the energies and the stated limits.

Configurations are joint angles (or slide positions) in Pinocchio's velocity order,
shape (nv,): a URDF `continuous` joint, which Pinocchio stores as (cos q, sin q), is
fed from its angle here and nowhere else, so MuJoCo's qpos and these angles are the
same numbers joint by joint (matched by name).

Frame quantities are LOCAL_WORLD_ALIGNED: the frame's origin, with linear and angular
parts in world axes, [v; omega] for the Jacobian (shape (6, nv)) and the drift.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from validate.arrays import FloatArray, IntArray
from validate.engines import pinocchio_model
from validate.engines.frames import NO_LIMIT
from validate.errors import ValidateError

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class Robot:
    """A URDF as Pinocchio reads it, and the frame `track` moves.

    Attributes:
        model: Pinocchio's model of the URDF (its parser; not changed).
        names: Joint names in Pinocchio's velocity order, length nv.
        frame: The moved frame's name; frame_id its index.
        parent_joint: The joint the frame rides on.
        placement: The frame in its parent joint's frame: (position [m] (3,), rotation (3, 3)).
        chain: The joints that move the frame, base first (the others do not move it).
    """

    model: pin.Model
    names: tuple[str, ...]
    frame: str
    frame_id: int
    parent_joint: str
    placement: tuple[FloatArray, FloatArray]
    chain: tuple[str, ...]

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    @cached_property
    def _coordinates(self) -> tuple[IntArray, IntArray, IntArray, IntArray]:
        """Index arrays: (q of 1-coordinate joints, their v; cos slots of continuous
        joints, their v), so :func:`configuration` needs no Python loop over joints."""
        one_q: list[int] = []
        one_v: list[int] = []
        two_q: list[int] = []
        two_v: list[int] = []
        for joint in list(self.model.joints)[1:]:
            (one_q if joint.nq == 1 else two_q).append(joint.idx_q)
            (one_v if joint.nq == 1 else two_v).append(joint.idx_v)
        return tuple(np.array(x, dtype=int) for x in (one_q, one_v, two_q, two_v))  # type: ignore[return-value]


def load(path: Path, frame: str | None) -> Robot:
    """The URDF at `path` and its frame `frame` (None: the tip of its longest chain).

    Raises:
        ValidateError: Pinocchio cannot read the file, a joint it reads has more than one
            degree of freedom, or the URDF has no such frame (the message lists the
            frames on the chain's tip side).
    """
    model = pinocchio_model.load(path, fmt="urdf")
    where = pinocchio_model.layout(model)  # refuses joints of several dof
    names = tuple(sorted(where, key=lambda n: where[n].idx_v))
    frames = [f.name for f in model.frames]
    if frame is None:
        frame = _tip(model)
    if not model.existFrame(frame):
        near = [f for f in frames if frame.lower() in f.lower()][:5]
        hint = f" (frames with that name in them: {', '.join(near)})" if near else ""
        raise ValidateError(f"{path} has no frame named {frame!r}{hint}; pass --frame NAME")
    # A link and the fixed joint to it may share a name: the link's frame (BODY) is meant.
    named = [k for k, f in enumerate(model.frames) if f.name == frame]
    fid = next((k for k in named if model.frames[k].type == pin.FrameType.BODY), named[0])
    f = model.frames[fid]
    joint = int(f.parentJoint)
    if joint == 0:
        raise ValidateError(f"frame {frame!r} of {path} is fixed to the world: no joint moves it")
    chain = tuple(str(model.names[j]) for j in model.supports[joint].tolist()[1:])
    placement = (np.array(f.placement.translation), np.array(f.placement.rotation))
    return Robot(model, names, frame, fid, str(model.names[joint]), placement, chain)


def _tip(model: pin.Model) -> str:
    """The last frame on the robot's hand: down the tree of joints from the base while
    each joint carries exactly one more, to the joint after which the tree branches (a
    hand's fingers) or ends (its last link or tool); on the deepest branch at the base."""
    children: dict[int, list[int]] = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        children[int(model.parents[j])].append(j)

    def depth(j: int) -> int:
        return 1 + max((depth(c) for c in children[j]), default=0)

    joint = max(children[0], key=depth)
    while len(children[joint]) == 1:
        joint = children[joint][0]
    # The links welded to that joint form a tree of fixed frames: its tool is the leaf
    # link nearest the joint (a flange or tool0, not a fixed finger's tip); the last such.
    frames = list(model.frames)
    on_it = [k for k, f in enumerate(frames) if int(f.parentJoint) == joint]
    parents = {int(frames[k].parentFrame) for k in on_it}

    def hops(k: int) -> int:
        n = 0
        while int(frames[k].parentJoint) == joint and frames[k].type != pin.FrameType.JOINT:
            k, n = int(frames[k].parentFrame), n + 1
        return n

    leaves = [k for k in on_it if k not in parents and frames[k].type == pin.FrameType.BODY]
    nearest = min((hops(k) for k in leaves), default=0)
    tips = [k for k in leaves if hops(k) == nearest] or on_it
    return str(frames[tips[-1]].name)


def configuration(robot: Robot, theta: FloatArray) -> FloatArray:
    """Pinocchio's q from joint angles in velocity order, shape (nv,) -> (nq,)."""
    one_q, one_v, two_q, two_v = robot._coordinates
    if not len(two_q):
        return np.asarray(theta, dtype=float)
    q = np.empty(robot.model.nq)
    q[one_q] = theta[one_v]
    q[two_q], q[two_q + 1] = np.cos(theta[two_v]), np.sin(theta[two_v])
    return q


def pose(robot: Robot, data: pin.Data, theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The frame's origin [m], shape (3,), and rotation, shape (3, 3), in the world."""
    pin.framesForwardKinematics(robot.model, data, configuration(robot, theta))
    placement = data.oMf[robot.frame_id]
    return np.array(placement.translation), np.array(placement.rotation)


def jacobian(robot: Robot, data: pin.Data, theta: FloatArray) -> FloatArray:
    """[v; omega] of the frame per joint rate, world axes, shape (6, nv)."""
    q = configuration(robot, theta)
    return np.array(pin.computeFrameJacobian(robot.model, data, q, robot.frame_id, _WORLD))


def pose_and_jacobian(
    robot: Robot, data: pin.Data, theta: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`pose` and :func:`jacobian` from one forward-kinematics pass."""
    q = configuration(robot, theta)
    jac = np.array(pin.computeFrameJacobian(robot.model, data, q, robot.frame_id, _WORLD))
    pin.updateFramePlacement(robot.model, data, robot.frame_id)
    placement = data.oMf[robot.frame_id]
    return np.array(placement.translation), np.array(placement.rotation), jac


def drift(robot: Robot, data: pin.Data, theta: FloatArray, omega: FloatArray) -> FloatArray:
    """The frame's classical acceleration at zero joint acceleration, world axes, (6,):
    [p''; omega'] = J alpha + drift (Pinocchio's `getFrameClassicalAcceleration`)."""
    q = configuration(robot, theta)
    pin.forwardKinematics(robot.model, data, q, omega, np.zeros(robot.nv))
    acc = pin.getFrameClassicalAcceleration(robot.model, data, robot.frame_id, _WORLD)
    return np.concatenate([acc.linear, acc.angular])


def log3(rotation: FloatArray) -> FloatArray:
    """The rotation vector [rad] of a rotation matrix, shape (3,)."""
    return np.array(pin.log3(rotation))


def rnea(robot: Robot, theta: FloatArray, omega: FloatArray, alpha: FloatArray) -> FloatArray:
    """Joint torques by RNEA [N*m] (or [N]), states and result shape (n, nv)."""
    return pinocchio_model.rnea_by_name(robot.model, robot.names, theta, omega, alpha)


def damping(robot: Robot) -> FloatArray:
    """The URDF's viscous joint damping (`<dynamics damping>`) as Pinocchio reads it
    [N*m*s/rad] (or [N*s/m]), in velocity order, shape (nv,): RNEA has no term for it, so
    `track`'s torques add D q' (:func:`with_damping`)."""
    return np.array(robot.model.damping, dtype=float)


def with_damping(robot: Robot, tau: FloatArray, omega: FloatArray) -> FloatArray:
    """`tau` + D q' [N*m]: the torque that moves the damped joints as `tau` moves the
    undamped ones, shapes (n, nv)."""
    return tau + omega * damping(robot)


def crba_nle(robot: Robot, theta: FloatArray, omega: FloatArray, alpha: FloatArray) -> FloatArray:
    """Joint torques as M(q) alpha + nonLinearEffects(q, omega) [N*m], shape (n, nv):
    CRBA's mass matrix and the bias forces, a second algorithm on the same model."""
    model, data = robot.model, robot.model.createData()
    tau = np.empty_like(alpha)
    for k in range(len(theta)):
        q = configuration(robot, theta[k])
        upper = np.triu(pin.crba(model, data, q))
        mass = upper + np.triu(upper, 1).T
        tau[k] = mass @ alpha[k] + pin.nonLinearEffects(model, data, q, omega[k])
    return tau


def energies(robot: Robot, theta: FloatArray, omega: FloatArray) -> FloatArray:
    """(potential, kinetic) by Pinocchio [J], shape (n, 2), MuJoCo's order of `energy`."""
    model, data = robot.model, robot.model.createData()
    out = np.empty((len(theta), 2))
    for k in range(len(theta)):
        q = configuration(robot, theta[k])
        out[k, 1] = pin.computeKineticEnergy(model, data, q, omega[k])
        out[k, 0] = pin.computePotentialEnergy(model, data, q)
    return out


@dataclass(frozen=True)
class Limits:
    """What the URDF states per joint, in velocity order, shape (nv,); +-inf where none.

    Attributes:
        lower, upper: Position limits [rad] or [m].
        effort: Largest |torque| [N*m] or |force| [N].
        velocity: Largest |rate| [rad/s] or [m/s].
    """

    lower: FloatArray
    upper: FloatArray
    effort: FloatArray
    velocity: FloatArray


def limits(robot: Robot) -> Limits:
    """The URDF's limits; a continuous joint has no position limit."""
    model = robot.model
    lower, upper = np.full(robot.nv, -np.inf), np.full(robot.nv, np.inf)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq == 1:
            lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
            if abs(lo) < NO_LIMIT and abs(hi) < NO_LIMIT and lo < hi:
                lower[joint.idx_v], upper[joint.idx_v] = lo, hi

    def stated(values: FloatArray) -> FloatArray:
        v = np.array(values, dtype=float)
        return np.where((v > 0) & (v < NO_LIMIT), v, np.inf)

    return Limits(lower, upper, stated(model.effortLimit), stated(model.velocityLimit))


def gravity(robot: Robot) -> FloatArray:
    """Pinocchio's gravity vector [m/s^2], shape (3,) (a URDF states none: (0, 0, -9.81))."""
    return np.array(robot.model.gravity.linear)


def is_serial_arm(path: Path, *, gripper_joints: int) -> bool:
    """Whether the URDF is an arm: 2 or more joints, all but `gripper_joints` of them on
    the chain to its deepest joint.

    Raises:
        ValidateError: Pinocchio cannot read it.
    """
    model = pinocchio_model.load(path, fmt="urdf")
    if model.nv < 2:
        return False
    if any(j.nv != 1 for j in list(model.joints)[1:]):
        return False
    deepest = max(range(model.njoints), key=lambda j: len(model.supports[j]))
    return len(model.supports[deepest]) - 1 >= model.nv - gripper_joints
