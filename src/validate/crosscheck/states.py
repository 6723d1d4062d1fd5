"""The cross-check's inputs: which format a file is, and seeded random joint states."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from validate.arrays import FloatArray
from validate.crosscheck import refusals
from validate.engines import mujoco_model
from validate.errors import ValidateError

# Random states: q uniform over each joint's range (or [-pi, pi] without limits),
# qd and qdd uniform in [-max, max]: speeds and accelerations a robot joint reaches.
QD_MAX = 5.0  # [rad/s]
QDD_MAX = 20.0  # [rad/s^2]
STATES = 1000
# A free joint's position is drawn in [-FREE_REACH, FREE_REACH] m per axis (the body
# anywhere within a metre of the origin: RNEA and mj_inverse without contacts do not
# depend on it, contacts do), its orientation uniform over the rotations, and its
# linear and angular velocities and accelerations like a joint's, in m/s and rad/s.
FREE_REACH = 1.0  # [m]


def model_format(path: Path) -> str:
    """ "urdf" or "mjcf", from the file's root element.

    Raises:
        ValidateError: a missing file, or XML whose root is neither <robot> nor <mujoco>.
    """
    if not path.is_file():
        raise ValidateError(f"model file {path} does not exist; give an MJCF or URDF file")
    if path.suffix.lower() == ".xacro" or path.name.lower().endswith(".urdf.xacro"):
        raise ValidateError(
            f"model file {path} is a xacro macro file, not a URDF; expand it first "
            "(xacro FILE > robot.urdf) and give the URDF"
        )
    if path.suffix.lower() == ".srdf":
        raise ValidateError(
            f"model file {path} is an SRDF (semantic groups and collision pairs, no "
            "dynamics); give the robot's URDF"
        )
    try:
        root = refusals.xml_root(path).tag  # whitespace before <?xml allowed, as both do
    except ET.ParseError as exc:
        line = exc.position[0]
        raise ValidateError(
            f"model file {path} is not readable XML: {exc}; correct the XML at line {line}"
        ) from None
    except OSError as exc:
        raise ValidateError(f"model file {path} is not readable XML: {exc}") from None
    formats = {"robot": "urdf", "mujoco": "mjcf"}
    if root not in formats:
        raise ValidateError(
            f"model file {path} has root element <{root}>; expected <robot> (URDF) or "
            "<mujoco> (MJCF)"
        )
    return formats[root]


def sample_range(joint: mujoco_model.Joint) -> tuple[float, float]:
    """Where to draw a joint's q: its limits when it has them, else [-pi, pi].

    A hinge's dynamics repeat every 2 pi, so a hinge range wider than a turn (URDFs write
    +-1e308 for "continuous") is sampled over one turn; unbounded numbers would overflow.
    """
    if joint.kind == "free":
        return (-FREE_REACH, FREE_REACH)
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


def model_states(
    joints: tuple[mujoco_model.Joint, ...], *, n: int, seed: int, qd_max: float, qdd_max: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Seeded states of MuJoCo's joints: q (n, nq), qd and qdd (n, nv), in its order.

    Without a free joint exactly :func:`sample_states` of the joints' ranges. A free
    joint's 7 qpos: a position in its range per axis and a unit quaternion (w, x, y, z)
    uniform over the rotations (a normalized 4-d Gaussian); its 6 dofs like a joint's.
    """
    ranges = [sample_range(j) for j in joints]
    if all(j.kind != "free" for j in joints):
        return sample_states(ranges, n=n, seed=seed, qd_max=qd_max, qdd_max=qdd_max)
    rng = np.random.default_rng(seed)
    columns, nv = [], 0
    for joint, (lo, hi) in zip(joints, ranges, strict=True):
        if joint.kind == "free":
            quat = rng.normal(size=(n, 4))
            columns += [
                rng.uniform(lo, hi, size=(n, 3)),
                quat / np.linalg.norm(quat, axis=1)[:, None],
            ]
            nv += 6
        else:
            columns.append(rng.uniform(lo, hi, size=(n, 1)))
            nv += 1
    qd = rng.uniform(-qd_max, qd_max, size=(n, nv))
    qdd = rng.uniform(-qdd_max, qdd_max, size=(n, nv))
    return np.concatenate(columns, axis=1), qd, qdd
