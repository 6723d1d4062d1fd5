"""Attribution: which effect explains how much of the gap between mj_inverse and RNEA.

Each effect is switched off in MuJoCo (armature zeroed in both libraries, Pinocchio
given MuJoCo's gravity), alone and in sequence; an effect *explains* the part of the gap
that disappears with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.arrays import FloatArray
from validate.engines import mujoco_model, pinocchio_model

# (effect, what it is, how it is switched off), in the order they are switched off.
STEPS = (
    ("contacts", "contacts between geoms", "mjDSBL_CONTACT in MuJoCo; RNEA has no contacts"),
    (
        "constraints",
        "joint limits, friction loss and equality constraints",
        "mjDSBL_LIMIT, FRICTIONLOSS and EQUALITY in MuJoCo; RNEA has no constraints",
    ),
    ("damping", "joint damping", "mjDSBL_DAMPER in MuJoCo; RNEA ignores damping"),
    (
        "springs",
        "joint springs, gravity compensation and fluid forces",
        "mjDSBL_SPRING in MuJoCo (with DAMPER: no passive force at all); RNEA has none",
    ),
    ("armature", "rotor inertia (armature)", "zeroed in both libraries"),
    ("gravity", "gravity", "Pinocchio given MuJoCo's gravity vector"),
)
EFFECTS = tuple(effect for effect, _, _ in STEPS)


@dataclass(frozen=True)
class Gap:
    """|tau_MuJoCo - tau_RNEA| over the states, per state the largest over joints [N*m]."""

    max: float
    p50: float
    p90: float
    p99: float
    worst_joint: str
    worst_state: int

    @classmethod
    def of(cls, diff: FloatArray, names: tuple[str, ...]) -> Gap:
        per_state = np.abs(diff).max(axis=1)
        k = int(np.argmax(per_state))
        p50, p90, p99 = (float(x) for x in np.percentile(per_state, [50, 90, 99]))
        return cls(
            max=float(per_state[k]),
            p50=p50,
            p90=p90,
            p99=p99,
            worst_joint=names[int(np.argmax(np.abs(diff[k])))],
            worst_state=k,
        )


@dataclass(frozen=True)
class Step:
    """One effect of the attribution.

    Attributes:
        effect: Key, e.g. "damping".
        what: What the effect is.
        how: How it is switched off.
        model_has: What the model has of it (e.g. damping per joint).
        torque: Largest change of MuJoCo's (or both) torques when it alone is off [N*m].
        alone: The gap with only this effect off.
        after: The gap with this and every earlier effect off.
        explains: Whether switching it off removed more than the bound of the gap.
    """

    effect: str
    what: str
    how: str
    model_has: str
    torque: float
    alone: Gap
    after: Gap
    explains: bool


class Pair:
    """Both libraries on the same states, with effects switched off by name.

    "armature" is zeroed in both, "gravity" means Pinocchio takes MuJoCo's gravity
    vector; every other effect is switched off in MuJoCo alone (RNEA has none of them).
    """

    def __init__(
        self, mj_model: Any, pin_model: Any, names: tuple[str, ...], states: tuple[FloatArray, ...]
    ) -> None:
        self.mj_model, self.pin_model, self.names = mj_model, pin_model, names
        self.q, self.qd, self.qdd = states
        self.gravity_mujoco = mujoco_model.gravity(mj_model)
        self.full = mujoco_model.inverse(mj_model, self.q, self.qd, self.qdd)

    def mujoco(self, off: tuple[str, ...]) -> FloatArray:
        off = tuple(e for e in off if e != "gravity")
        if not off:
            return self.full.tau
        return mujoco_model.inverse(self.mj_model, self.q, self.qd, self.qdd, off=off).tau

    def rnea(self, off: tuple[str, ...]) -> FloatArray:
        return pinocchio_model.rnea_by_name(
            self.pin_model, self.names, self.q, self.qd, self.qdd,
            zero_armature="armature" in off,
            gravity=np.array(self.gravity_mujoco) if "gravity" in off else None,
        )  # fmt: skip

    def gap(self, off: tuple[str, ...]) -> Gap:
        return Gap.of(self.mujoco(off) - self.rnea(off), self.names)


def attribute(
    pair: Pair, joints: tuple[mujoco_model.Joint, ...], *, bound: float
) -> tuple[tuple[Step, ...], Gap]:
    """Switches the effects off in turn; returns each step and the gap after all of them."""
    n = len(pair.q)
    armature_pin = pinocchio_model.armature(pair.pin_model, pair.names).tolist()
    has = {
        "contacts": f"{pair.full.contact_states} of {n} states have contacts",
        "constraints": f"{pair.full.constraint_states} of {n} states have limit, friction or "
        f"equality rows; limited joints: {[j.name for j in joints if j.limited] or 'none'}",
        "damping": f"damping {[j.damping for j in joints]}",
        "springs": f"stiffness {[j.stiffness for j in joints]}",
        "armature": f"MuJoCo {[j.armature for j in joints]}, Pinocchio {armature_pin}",
        "gravity": f"MuJoCo {pair.gravity_mujoco}, Pinocchio "
        f"{pinocchio_model.gravity(pair.pin_model)}",
    }
    plain_mj, plain_pin = pair.mujoco(()), pair.rnea(())
    steps = []
    before = pair.gap(())
    off: tuple[str, ...] = ()
    for effect, what, how in STEPS:
        alone_mj, alone_pin = pair.mujoco((effect,)), pair.rnea((effect,))
        off = (*off, effect)
        after = pair.gap(off)
        moved = np.concatenate([plain_mj - alone_mj, plain_pin - alone_pin])
        steps.append(
            Step(
                effect=effect,
                what=what,
                how=how,
                model_has=has[effect],
                torque=float(np.abs(moved).max()),
                alone=Gap.of(alone_mj - alone_pin, pair.names),
                after=after,
                explains=before.max - after.max > bound,
            )
        )
        before = after
    return tuple(steps), before
