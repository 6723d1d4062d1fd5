"""The robot's contacts with itself over the cross-check's states, and its weight's torque.

Random states put links inside each other: MuJoCo then adds contact forces RNEA does not
have (the attribution removes them), and a model whose links overlap in most states, or
whose contacts push with forces far beyond what the robot's weight asks of its joints,
is one to look at before trusting it. These are the numbers for that caution.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines.frames import mujoco_size

_G0 = 9.80665  # [m/s^2], the weight's scale when the model has no gravity


@dataclass(frozen=True)
class SelfContacts:
    """States in which two bodies of the robot touch.

    Attributes:
        states: States with at least one such contact.
        pair: The pair of bodies touching most often, "a / b" ("" when none).
    """

    states: int
    pair: str


def robot_bodies(model: mujoco.MjModel, *, urdf: bool) -> FloatArray:
    """Each body's tree (its root body's id), -1 for the environment.

    A URDF holds the robot only: its root link is fused into the world body, which is
    then the robot's too. In an MJCF the world body's geoms (a floor) are the
    environment, and a robot is the tree under one child of the world.
    """
    roots = np.asarray(model.body_rootid, dtype=float)
    if urdf:
        return np.zeros(model.nbody)
    roots[0] = -1
    return roots


class SelfContactCount:
    """Counts, state by state, the contacts between bodies of one robot tree: called on an
    MjData whose contacts are a state's (after its mj_inverse, or mj_kinematics and
    mj_collision); :meth:`result` gives what the states showed."""

    def __init__(self, model: mujoco.MjModel, *, urdf: bool) -> None:
        self.model, self.urdf = model, urdf
        self.tree = robot_bodies(model, urdf=urdf)
        self.counts: dict[tuple[int, int], int] = {}
        self.states = 0

    def __call__(self, data: mujoco.MjData) -> None:
        ncon = data.ncon
        if ncon == 0:
            return
        tree = self.tree
        bodies = self.model.geom_bodyid[data.contact.geom[:ncon]]
        same = (tree[bodies[:, 0]] == tree[bodies[:, 1]]) & (tree[bodies[:, 0]] >= 0)
        if not same.any():
            return
        self.states += 1
        # Each touching pair once a state, (smaller id, larger id): sorted in numpy, not
        # per contact in Python (talos_reduced has some 45 contacts a state).
        for a, b in set(map(tuple, np.sort(bodies[same], axis=1).tolist())):
            self.counts[(a, b)] = self.counts.get((a, b), 0) + 1

    def result(self) -> SelfContacts:
        pair, counts = "", self.counts
        if counts:
            a, b = max(counts, key=lambda p: (counts[p], -p[0], -p[1]))
            pair = f"{_name(self.model, a, self.urdf)} / {_name(self.model, b, self.urdf)}"
        return SelfContacts(states=self.states, pair=pair)


def weight_torque(model: mujoco.MjModel) -> float:
    """The robot's weight times its reach [N*m]: the largest torque gravity asks of a joint.

    Total mass x |g| (9.80665 m/s^2 when the model has none) x the reach of its body tree.
    """
    g = float(np.linalg.norm(model.opt.gravity)) or _G0
    return float(np.sum(model.body_mass)) * g * mujoco_size(model).reach


def _name(model: mujoco.MjModel, body: int, urdf: bool) -> str:
    if body == 0 and urdf:
        return "the root link (fused into MuJoCo's world)"
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body {body}"
