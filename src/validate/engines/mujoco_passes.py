"""`mj_inverse` as loaded and with effects switched off, all in one loop over the states.

The attribution evaluates `mj_inverse` on the same states with several sets of effects
switched off. One pass per set (:func:`validate.engines.mujoco_model.inverse`) repeats
the position stage, and with it collision detection, the bulk of a contact-rich
model's cost (talos_reduced: 136 of 145 us a state). :func:`inverses` runs the
as-loaded `mj_inverse` on a state, then each switched-off copy of the model on the same
MjData, recomputing only what a switch can change:

* the joint-space inertia (`mj_makeM`, `mj_factorM`): armature;
* the contacts: cleared by `mj_collision` where a copy has contacts off (MuJoCo returns
  before detecting anything); a copy with contacts on keeps the as-loaded pass's, which
  depend only on qpos and geometry the copies share;
* the constraint rows (`mj_makeConstraint`, and `mj_projectConstraint` where
  mjENBL_DIAGEXACT asks `mj_invPosition` for it): limits, friction loss, equality;

then `mj_inverseSkip(..., mjSTAGE_POS, ...)` for the velocity and acceleration stages.
A copy with only passive forces off (damping, springs, gravcomp, fluid, tendons) skips
the three: its position stage is the as-loaded one, or that of the copy before it with
the same position effects. Kinematics, tendons and transmissions are the as-loaded
pass's: no switch changes them. Copies with contacts on go first, before any copy clears
the contacts. The torques, row counts and warnings are bit for bit those of one plain
pass per set (tests/test_crosscheck_passes.py, on every combination of effects).

Where that reasoning is not checked, each set gets its plain pass instead: models with
flexes (their implicit metric is built in the position stage by a function the Python
bindings do not expose), with sleeping, IPC or speculative contacts enabled (position
stages this module has not been checked against), and runs in which MuJoCo warned (a
shared MjData would mix the passes' warnings; the plain passes keep each pass's own).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from validate.arrays import FloatArray
from validate.engines.mujoco_model import (
    Inverse,
    inverse,
    switched_off,
    warning_texts,
    warnings,
)

_E = mujoco.mjtEnableBit
# Enable flags under which the shared position stage is not used (see the module doc).
_UNCHECKED = int(_E.mjENBL_SLEEP) | int(_E.mjENBL_IPC) | int(_E.mjENBL_SPECULATIVE)
# The effects whose switch changes the position stage (the inertia, the contacts, the
# constraint rows); the others act in the velocity stage (passive forces).
POSITION_EFFECTS = ("contacts", "constraints", "armature")
_CONTACTS_OFF = int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(
    mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
)


def shares_position_stage(model: mujoco.MjModel) -> bool:
    """Whether :func:`inverses` may share one position stage among the sets of effects."""
    return model.nflex == 0 and not model.opt.enableflags & _UNCHECKED


def inverses(
    model: mujoco.MjModel,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    offs: Sequence[tuple[str, ...]],
    *,
    visit: Callable[[mujoco.MjData], None] | None = None,
) -> dict[tuple[str, ...], Inverse]:
    """`mj_inverse` as loaded and with each set of effects in `offs` switched off.

    Args:
        model: The compiled model; not changed.
        q, qd, qdd: Joint positions, velocities, accelerations, shape (n, nv).
        offs: Sets of names from EFFECTS; () (as loaded) is always evaluated.
        visit: Called on an MjData holding each state's as-loaded contacts, state by state
            (after its as-loaded mj_inverse; where the passes are not shared, after
            mj_kinematics and mj_collision): the cross-check's self-contact count
            without a collision pass of its own.

    Returns:
        Set -> its `Inverse` (tau in [N*m] or [N], shape (n, nv)), for () and every set
        in `offs`; bit for bit what `mujoco_model.inverse(model, q, qd, qdd, off=set)`
        returns, warnings included.
    """
    keys = [(), *dict.fromkeys(tuple(off) for off in offs if off)]
    if not shares_position_stage(model):
        if visit is not None:
            _visit(model, q, visit)
        return {key: inverse(model, q, qd, qdd, off=key) for key in keys}
    found = _shared(model, q, qd, qdd, keys[1:], visit)
    if found is None:  # MuJoCo warned: each pass on its own, so each has its warnings
        return {key: inverse(model, q, qd, qdd, off=key) for key in keys}
    return found


def _shared(
    model: mujoco.MjModel,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    offs: list[tuple[str, ...]],
    visit: Callable[[mujoco.MjData], None] | None,
) -> dict[tuple[str, ...], Inverse] | None:
    """The shared-MjData loop; None when MuJoCo warned on any pass (`visit` has then
    seen every state all the same: contacts do not depend on warnings)."""
    n, nv = len(q), model.nv  # q is (n, nq): a free joint has 7 qpos, 6 dofs
    copies = [switched_off(model, off) for off in offs]
    clears = [bool(c.opt.disableflags & _CONTACTS_OFF) for c in copies]
    stages = [tuple(e for e in off if e in POSITION_EFFECTS) for off in offs]
    # Copies that keep the as-loaded contacts run before any copy clears them; copies
    # with the same position stage run one after the other, so that it is built once.
    order = sorted(range(len(offs)), key=lambda i: (clears[i], stages[i]))
    diag_exact = [bool(c.opt.enableflags & _E.mjENBL_DIAGEXACT) for c in copies]
    data = mujoco.MjData(model)
    # Each attribute access of an MjData builds a new array: take the views once.
    qpos, qvel, qacc, qfrc = data.qpos, data.qvel, data.qacc, data.qfrc_inverse
    taus: list[FloatArray] = [np.empty((n, nv)) for _ in range(len(offs) + 1)]
    # Per pass (the as-loaded one last): states with contacts, with other constraint rows.
    contact_states, constraint_states = [0] * (len(offs) + 1), [0] * (len(offs) + 1)
    skip_pos = int(mujoco.mjtStage.mjSTAGE_POS)
    # The passes in their order, each with whether it rebuilds the position stage: the
    # same at every state, the as-loaded pass's (no effect off) being the first built.
    plan: list[tuple[mujoco.MjModel, FloatArray, int, bool, bool, bool]] = []
    built: tuple[str, ...] = ()
    for i in order:
        plan.append((copies[i], taus[i], i, stages[i] != built, clears[i], diag_exact[i]))
        built = stages[i]
    # The loop runs 1 + len(offs) passes a state: MuJoCo's functions bound once.
    inverse_, skip, make_m, factor_m = (
        mujoco.mj_inverse,
        mujoco.mj_inverseSkip,
        mujoco.mj_makeM,
        mujoco.mj_factorM,
    )
    collide, constrain, project = (
        mujoco.mj_collision,
        mujoco.mj_makeConstraint,
        mujoco.mj_projectConstraint,
    )
    loaded = taus[-1]
    with warning_texts() as texts:
        for k in range(n):
            qpos[:] = q[k]
            qvel[:] = qd[k]
            qacc[:] = qdd[k]
            inverse_(model, data)
            if visit is not None:  # before any copy clears the contacts
                visit(data)
            loaded[k] = qfrc
            contact_states[-1] += data.ncon > 0
            # Equality, friction-loss and limit rows: every row but the contacts'.
            constraint_states[-1] += data.ne + data.nf + data.nl > 0
            for copy, tau, i, rebuild, clear, diag in plan:
                if rebuild:
                    make_m(copy, data)
                    factor_m(copy, data)
                    if clear:
                        collide(copy, data)
                    constrain(copy, data)
                    if diag:
                        project(copy, data)
                # Sensors read the state and never write the forces mj_inverse sums;
                # the as-loaded pass computes them (and reports their warnings).
                skip(copy, data, skip_pos, 1)
                tau[k] = qfrc
                contact_states[i] += data.ncon > 0
                constraint_states[i] += data.ne + data.nf + data.nl > 0
    said = warnings(data, texts)
    if said:
        return None
    return {
        off: Inverse(taus[i], contact_states[i], constraint_states[i], said)
        for i, off in zip([-1, *range(len(offs))], [(), *offs], strict=True)
    }


def _visit(model: mujoco.MjModel, q: FloatArray, visit: Callable[[mujoco.MjData], None]) -> None:
    """`visit` on each state's contacts, from mj_kinematics and mj_collision."""
    data = mujoco.MjData(model)
    for k in range(q.shape[0]):
        data.qpos[:] = q[k]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        visit(data)
