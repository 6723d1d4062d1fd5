"""Attribution: which effect explains how much of the gap between mj_inverse and RNEA.

Each effect is removed from the loaded model alone, and in sequence after the ones
before it (switched off in MuJoCo; armature zeroed in both libraries; Pinocchio given
MuJoCo's gravity). An effect is *part of the gap* when removing it moves the gap
d = tau_MuJoCo - tau_RNEA, on some state and joint, by more than the bound, alone or in
sequence: the per-state change is measured, not the change of the maximum, so an effect
that moves the torques by 1.5 N*m under a 600 N*m one is still named. The set of effects
named is completed so that removing exactly those leaves the rigid-body gap: `--allow`
of exactly them passes, of fewer fails naming the missing ones.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from validate.arrays import FloatArray
from validate.engines import free_joint, inertial, mujoco_model, mujoco_passes, pinocchio_model

# (effect, what it is, what is done to remove it, how), in the order they are removed.
# Gravity compensation and fluid go before damping and springs: with both DAMPER and
# SPRING set MuJoCo drops every passive force, so in turn they would take those along.
STEPS = (
    ("contacts", "contacts between geoms", "contacts off",
     "mjDSBL_CONTACT in MuJoCo; RNEA has no contacts"),
    ("constraints", "joint limits, friction loss and equality constraints", "constraints off",
     "mjDSBL_LIMIT, FRICTIONLOSS and EQUALITY in MuJoCo; RNEA has no constraints"),
    ("gravcomp", "gravity compensation of bodies", "gravity compensation off",
     "body_gravcomp zeroed in MuJoCo; RNEA has none"),
    ("fluid", "fluid forces (density, viscosity, wind)", "fluid forces off",
     "density, viscosity and wind zeroed in MuJoCo; RNEA has none"),
    ("damping", "joint and tendon damping", "damping off",
     "mjDSBL_DAMPER in MuJoCo; RNEA ignores damping"),
    ("springs", "joint and tendon springs", "springs off",
     "mjDSBL_SPRING in MuJoCo; RNEA has no springs"),
    ("armature", "rotor inertia (armature)", "armature zeroed", "zeroed in both libraries"),
    ("gravity", "gravity", "gravity aligned", "Pinocchio given MuJoCo's gravity vector"),
)  # fmt: skip
EFFECTS = tuple(effect for effect, _, _, _ in STEPS)
# The combinations attribute() removes: each effect alone, and each after those above it.
PLANNED = (*((e,) for e in EFFECTS), *(EFFECTS[: i + 1] for i in range(len(EFFECTS))))
DONE = {effect: done for effect, _, done, _ in STEPS}


def removed(effects: tuple[str, ...]) -> str:
    """What was done, in words: "damping off, gravity aligned"; "nothing" for none."""
    return ", ".join(DONE[e] for e in EFFECTS if e in effects) or "nothing"


_QUANTILES = np.array([50, 90, 99]) / 100


def percentiles(x: FloatArray) -> FloatArray:
    """The 50th, 90th and 99th percentiles of `x`, shape (n,): numpy's default ("linear")
    method bit for bit (tests/test_crosscheck_attribution.py), without np.percentile's
    import of numpy.ma, 40-140 ms of a fresh process's first call."""
    s = np.sort(np.asarray(x, dtype=float))
    if np.isnan(s[-1]):  # sorted last; numpy's percentiles of them are nan
        return np.full(3, np.nan)
    virtual = (len(s) - 1) * _QUANTILES
    lo = np.floor(virtual).astype(np.intp)
    a, b, t = s[lo], s[np.minimum(lo + 1, len(s) - 1)], virtual - lo
    d = b - a
    return np.where(t >= 0.5, b - d * (1 - t), a + d * t)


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
        p50, p90, p99 = (float(x) for x in percentiles(per_state))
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
        done: What was done to remove it, e.g. "gravity aligned".
        how: How, in each library.
        model_has: What the model has of it (e.g. damping per joint).
        torque: Largest change of either library's torques when it alone is removed [N*m].
        moves_alone: Largest change of the gap d (per state and joint) when it alone is
            removed from the loaded model [N*m].
        moves_in_turn: Largest change of d when it is removed after every effect above
            it [N*m].
        alone: The gap with only this effect removed.
        after: The gap with this and every earlier effect removed.
        explains: Whether it is part of the gap: named in the verdict's "explained by",
            and must be allowed by `--allow`.
    """

    effect: str
    what: str
    done: str
    how: str
    model_has: str
    torque: float
    moves_alone: float
    moves_in_turn: float
    alone: Gap
    after: Gap
    explains: bool


def may_touch(model: Any) -> bool:
    """Whether any state can have a contact: two geoms, or a flex, to make one."""
    return bool(model.ngeom >= 2 or model.nflex > 0)


def may_constrain(model: Any) -> bool:
    """Whether any state can have a limit, friction-loss or equality row (not a contact)."""
    rows = (model.jnt_limited, model.tendon_limited, model.dof_frictionloss,
            model.tendon_frictionloss)  # fmt: skip
    return bool(model.neq > 0 or model.nflex > 0 or any(np.any(r) for r in rows))


class Pair:
    """Both libraries on the same states, with effects removed by name.

    "armature" is zeroed in both, "gravity" means Pinocchio takes MuJoCo's gravity
    vector; every other effect is switched off in MuJoCo alone (RNEA has none of them).
    Each combination is evaluated once, and an effect the model does not have (no
    contact on any state, every damping coefficient zero, the same gravity, ...) is
    left out of the combination: removing it cannot change the result. The MuJoCo
    passes of PLANNED and of `wanted` are made together, in one loop over the states
    (:func:`validate.engines.mujoco_passes.inverses`); any other combination asked for
    gets a pass of its own. `visit` is given each state's as-loaded contacts in that
    loop (the cautions' self-contact count, without a collision pass of its own).
    """

    def __init__(
        self,
        mj_model: Any,
        pin_model: Any,
        names: tuple[str, ...],
        states: tuple[FloatArray, ...],
        *,
        wanted: tuple[tuple[str, ...], ...] = (),
        visit: Callable[[Any], None] | None = None,
    ) -> None:
        self.mj_model, self.pin_model, self.names = mj_model, pin_model, names
        self.q, self.qd, self.qdd = states
        # The qpos and dof columns of MuJoCo's joints that `names` are, and each dof
        # column's joint (a free joint's 6 dofs all its name); MuJoCo's other joints are
        # joints Pinocchio's reading does not have (:mod:`.toplevel`).
        q_cols, v_cols, self.labels = free_joint.coordinates(mj_model, names)
        self._qcols: Any = q_cols
        self._cols: Any = v_cols
        self.gravity_mujoco = mujoco_model.gravity(mj_model)
        # Every combination attribute() removes, and those in `wanted`, in one loop over
        # the states sharing the as-loaded pass's position stage (mujoco_passes). Which
        # effects are absent by their coefficients is known before it; contacts and
        # constraints before it only where the model can make no such row (no two geoms;
        # no limit, friction loss or equality), else after it.
        coefficients = inertial.absent_effects(
            mj_model,
            contact_states=int(may_touch(mj_model)),
            constraint_states=int(may_constrain(mj_model)),
        )
        planned = [self._key(off, coefficients) for off in (*PLANNED, *wanted)]
        passes = mujoco_passes.inverses(mj_model, self.q, self.qd, self.qdd, planned, visit=visit)
        self.full = passes[()]
        self._absent = inertial.absent_effects(
            mj_model,
            contact_states=self.full.contact_states,
            constraint_states=self.full.constraint_states,
        )
        self._mj: dict[tuple[str, ...], FloatArray] = {}
        # Switching off an effect no state has changes no number (tests/
        # test_crosscheck_passes.py): a pass is kept under its key without it, a pass
        # computed for exactly that key first.
        for off in sorted(passes, key=lambda off: self._key(off, self._absent) != off):
            self._mj.setdefault(self._key(off, self._absent), passes[off].tau)
        self._pin: dict[tuple[bool, bool], FloatArray] = {}
        self._pin_armature = bool(np.any(pinocchio_model.armature(pin_model, names)))
        self._same_gravity = pinocchio_model.gravity(pin_model) == self.gravity_mujoco

    @staticmethod
    def _key(off: tuple[str, ...], absent: set[str]) -> tuple[str, ...]:
        """The MuJoCo pass that removing `off` takes: its effects the model has, in order."""
        return tuple(
            e for e in mujoco_model.EFFECTS if e in off and e != "gravity" and e not in absent
        )

    def mujoco(self, off: tuple[str, ...]) -> FloatArray:
        """MuJoCo's torques with `off` removed, on the joints of `names`."""
        return self.mujoco_all(off)[:, self._cols]

    def mujoco_all(self, off: tuple[str, ...]) -> FloatArray:
        """MuJoCo's torques with `off` removed, on every joint of MuJoCo's model."""
        key = self._key(off, self._absent)
        if key not in self._mj:
            self._mj[key] = mujoco_model.inverse(
                self.mj_model, self.q, self.qd, self.qdd, off=key
            ).tau
        return self._mj[key]

    def rnea(self, off: tuple[str, ...]) -> FloatArray:
        key = (
            "armature" in off and self._pin_armature,
            "gravity" in off and not self._same_gravity,
        )
        if key not in self._pin:
            c = self._cols
            self._pin[key] = pinocchio_model.rnea_by_name(
                self.pin_model, self.names, self.q[:, self._qcols], self.qd[:, c],
                self.qdd[:, c],
                zero_armature=key[0],
                gravity=np.array(self.gravity_mujoco) if key[1] else None,
            )  # fmt: skip
        return self._pin[key]

    def diff(self, off: tuple[str, ...]) -> FloatArray:
        return self.mujoco(off) - self.rnea(off)

    def gap(self, off: tuple[str, ...]) -> Gap:
        return Gap.of(self.diff(off), self.labels)


@dataclass(frozen=True)
class Attribution:
    """The steps, the gap with everything removed, and the effects the gap is made of.

    Attributes:
        steps: One per effect, in the order of EFFECTS.
        remaining: The gap with every effect removed (the rigid-body dynamics).
        explained_by: The effects that are part of the gap, in the order of EFFECTS.
        explained_gap: The gap with exactly those removed (what `--allow` of them gets).
    """

    steps: tuple[Step, ...]
    remaining: Gap
    explained_by: tuple[str, ...]
    explained_gap: Gap


def _largest(x: FloatArray) -> float:
    return float(np.abs(x).max()) if x.size else 0.0


def attribute(pair: Pair, has: dict[str, str], *, bound: float) -> Attribution:
    """Removes each effect alone and in turn; names the effects the gap is made of.

    Args:
        pair: Both libraries on the states.
        has: Effect -> what the model has of it, for the rows.
        bound: The agreement bound [N*m]: an effect moving the gap by more is part of it.
    """
    d_plain = pair.diff(())
    steps = []
    off: tuple[str, ...] = ()
    d_before = d_plain
    for effect, what, done, how in STEPS:
        d_alone = pair.diff((effect,))
        moved = np.concatenate(
            [pair.mujoco(()) - pair.mujoco((effect,)), pair.rnea(()) - pair.rnea((effect,))]
        )
        off = (*off, effect)
        d_after = pair.diff(off)
        moves_alone, moves_in_turn = _largest(d_plain - d_alone), _largest(d_before - d_after)
        steps.append(
            Step(
                effect=effect, what=what, done=done, how=how, model_has=has[effect],
                torque=_largest(moved), moves_alone=moves_alone, moves_in_turn=moves_in_turn,
                alone=Gap.of(d_alone, pair.labels), after=Gap.of(d_after, pair.labels),
                explains=max(moves_alone, moves_in_turn) > bound,
            )
        )  # fmt: skip
        d_before = d_after
    remaining = Gap.of(d_before, pair.labels)
    named = [s.effect for s in steps if s.explains]
    # Effects can interact (one hides another on the states drawn): complete the set,
    # in the order of EFFECTS, until removing exactly it leaves what removing all does.
    for effect in EFFECTS:
        if _largest(pair.diff(tuple(named)) - d_before) <= bound:
            break
        if (
            effect not in named
            and _largest(pair.diff((*named, effect)) - pair.diff(tuple(named))) > bound
        ):
            named.append(effect)
    explained_by = tuple(e for e in EFFECTS if e in named)
    steps = [s if s.explains or s.effect not in explained_by else _named(s) for s in steps]
    return Attribution(
        steps=tuple(steps),
        remaining=remaining,
        explained_by=explained_by,
        explained_gap=pair.gap(explained_by),
    )


def _named(step: Step) -> Step:
    return Step(**{**step.__dict__, "explains": True})


def model_has(pair: Pair, joints: tuple[mujoco_model.Joint, ...]) -> dict[str, str]:
    """Effect -> what the loaded model has of it, in words, for the attribution's rows."""
    n = len(pair.q)
    facts = inertial.passive_facts(pair.mj_model)
    armature_pin = pinocchio_model.armature(pair.pin_model, pair.names).tolist()
    tendon_damping = [(t, d) for t, _, d in facts.tendons if d]
    tendon_springs = [(t, k) for t, k, _ in facts.tendons if k]
    return {
        "contacts": f"{pair.full.contact_states} of {n} states have contacts",
        "constraints": f"{pair.full.constraint_states} of {n} states have limit, friction or "
        f"equality rows; limited joints: {[j.name for j in joints if j.limited] or 'none'}",
        "damping": f"joint damping {[j.damping for j in joints]}; tendon damping "
        f"{tendon_damping or 'none'}",
        "springs": f"joint stiffness {[j.stiffness for j in joints]}; tendon stiffness "
        f"{tendon_springs or 'none'}",
        "gravcomp": f"bodies compensated {list(facts.gravcomp) or 'none'}",
        "fluid": f"density {facts.density:g} kg/m^3, viscosity {facts.viscosity:g} Pa*s, "
        f"wind {facts.wind} m/s",
        "armature": f"MuJoCo {[j.armature for j in joints]}, Pinocchio {armature_pin}",
        "gravity": f"MuJoCo {pair.gravity_mujoco}, Pinocchio "
        f"{pinocchio_model.gravity(pair.pin_model)}",
    }
