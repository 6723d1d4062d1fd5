"""A recorded MuJoCo run, and where it stopped being the run asked for: diverged, or reset.

MuJoCo's `mj_step` checks each step: a position, velocity or acceleration that is NaN,
infinite or above mjMAXVAL makes it warn (mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC),
reset the data to the model's reference state at t = 0 and carry on from there; a bad
control is zeroed (mjWARN_BADCTRL). `mujoco.rollout` stops at the first warning and repeats
the last state to the end. `mj_forward` alone checks nothing. :func:`find_divergence`
reads a run's recorded rows and warnings and says where the run stopped being its own.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from validate.arrays import FloatArray

# The warnings of MuJoCo's checks of a step: a state or acceleration that is NaN, infinite
# or above mjMAXVAL makes mj_step reset the data to the model's reference state at t = 0
# (mj_checkPos, mj_checkVel, mj_checkAcc); a bad control is zeroed. After any of them the
# run is no longer the one asked for.
RESET_WARNINGS = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC", "mjWARN_BADCTRL")
# MuJoCo's own bound of a usable state value (mju_isBad): larger is "huge", as bad as NaN.
MAX_STATE_VALUE = float(mujoco.mjMAXVAL)


@dataclass(frozen=True)
class Divergence:
    """Where a run stopped being the run's.

    Attributes:
        step: The first row of the run that is not its state (1 to n): the step from
            row step - 1 went wrong; 0 when the initial state is unusable.
        t: The time of the last good state, row step - 1 [s] (NaN for step 0).
        how: What the rows show, e.g. "MuJoCo reset the state (time went back ...)".
        warnings: MuJoCo's warnings that say why: RESET_WARNINGS names with counts and
            MuJoCo's texts, e.g. "Nan, Inf or huge value in QACC at DOF 0. ... Time = 0.0300."
    """

    step: int
    t: float
    how: str
    warnings: tuple[str, ...]

    def describe(self) -> str:
        """One line for a check's detail: when it went wrong, how, and MuJoCo's words."""
        text = f"went wrong in the step from t = {self.t:.6g} s (step {self.step}): {self.how}"
        return text + (f"; MuJoCo: {'; '.join(self.warnings)}" if self.warnings else "")


def find_divergence(
    t: FloatArray, qpos: FloatArray, qvel: FloatArray, warnings: Sequence[str] = ()
) -> Divergence | None:
    """The first row of a run that is not its state, and why; None when every row is.

    A row is not the run's when a value is NaN, infinite or above MuJoCo's mjMAXVAL, or
    when time did not advance from the row before (MuJoCo reset the state to t = 0, or
    `mujoco.rollout` stopped at a warning and repeated the last state). A reset in the
    very first step leaves time advancing (0 to dt from the reset state); it shows as
    every later row repeating one state, with a RESET_WARNINGS warning. A warning alone,
    with every row usable, is not a divergence of this run: a batch's runs share their
    warnings (and the warnings check fails on it anyway).

    Args:
        t: Times [s], shape (n + 1,).
        qpos, qvel: States, shape (n + 1, nq), (n + 1, nv).
        warnings: The run's MuJoCo warnings ('mjWARN_NAME (count)' entries and texts).
    """
    t, qpos, qvel = (np.asarray(a, dtype=float) for a in (t, qpos, qvel))
    n = len(t) - 1
    said = why(warnings)
    with np.errstate(invalid="ignore", over="ignore"):
        values = np.concatenate([t[:, None], qpos.reshape(n + 1, -1), qvel.reshape(n + 1, -1)], 1)
        unusable = ~(np.abs(values) <= MAX_STATE_VALUE).all(axis=1)
        stalled = np.zeros(n + 1, dtype=bool)
        stalled[1:] = ~(np.diff(t) > 0)
    bad = np.flatnonzero(unusable | stalled)
    k = int(bad[0]) if len(bad) else n + 1
    reset_said = any(w.startswith(RESET_WARNINGS) for w in warnings)
    if k == 0:
        return Divergence(0, math.nan, "the initial state is NaN, infinite or huge", said)
    if reset_said and k > 1 and n >= 2 and (values[2:] == values[1]).all():
        k, how = 1, "MuJoCo reset the state in the first step (every later row repeats it)"
    elif k > n:
        return None
    elif unusable[k]:
        how = "the state became NaN, infinite or larger than MuJoCo's mjMAXVAL"
    elif t[k] < t[k - 1]:
        how = f"MuJoCo reset the state (time went back from {t[k - 1]:.6g} s to {t[k]:.6g} s)"
    else:
        how = "time stopped advancing (mujoco.rollout stops at a warning)"
    # MuJoCo's text names the time of the state it found bad: the huge row's own, or
    # the last good one's when its acceleration was bad (and the step reset it).
    when = float(t[k]) if unusable[k] and t[k] > t[k - 1] else float(t[k - 1])
    return Divergence(k, float(t[k - 1]), how, _own_texts(said, when))


def why(found: Sequence[str]) -> tuple[str, ...]:
    """The entries of `found` that say why a run diverged: RESET_WARNINGS and all texts."""
    return tuple(w for w in found if not w.startswith("mjWARN_") or w.startswith(RESET_WARNINGS))


# MuJoCo ends a warning's text with the time it found the state bad, to 4 decimals.
_TEXT_TIME = re.compile(r"Time = ([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)")


def _own_texts(said: tuple[str, ...], when: float) -> tuple[str, ...]:
    """MuJoCo's texts of `said` that name the time `when` [s]; all of `said` if none does.

    A batch's runs share their warnings (MuJoCo counts them per thread): a text naming
    another time is a neighbour's. The texts print the time to 4 decimals.
    """
    kept = []
    for text in said:
        match = _TEXT_TIME.search(text)
        if match is not None and abs(float(match[1]) - when) <= 0.5e-4 + 1e-12:
            kept.append(text)
    return tuple(kept) if kept else said


@dataclass(frozen=True)
class Rollout:
    """An open-loop run; arrays cover the initial state and every step, length n + 1.

    Rows from `divergence.step` on are NaN (t included): they are not the run's states.

    Attributes:
        t: Times in [s], shape (n + 1,).
        qpos: Joint angles [rad], shape (n + 1, 2).
        qvel: Joint rates [rad/s], shape (n + 1, 2).
        site: End-effector site position (x, y) in [m], recomputed from qpos, shape (n + 1, 2).
        warnings: Names of MuJoCo warnings raised during the run, with counts.
        divergence: Where the run diverged or MuJoCo reset it; None for a stable run.
            Found from the arrays and the warnings (:func:`find_divergence`) unless the
            maker of the run knows it better and gives it.
    """

    t: FloatArray
    qpos: FloatArray
    qvel: FloatArray
    site: FloatArray
    warnings: tuple[str, ...]
    divergence: Divergence | None = None

    def __post_init__(self) -> None:
        found = self.divergence
        if found is None:
            found = find_divergence(self.t, self.qpos, self.qvel, self.warnings)
        if found is None:
            return
        # Frozen: the NaN-filled copies replace the given arrays (the caller's stay as given).
        object.__setattr__(self, "divergence", found)
        for name in ("t", "qpos", "qvel", "site"):
            values = np.array(getattr(self, name), dtype=float)
            values[found.step :] = np.nan
            object.__setattr__(self, name, values)

    @property
    def stable(self) -> bool:
        """Whether the run went through without diverging or being reset."""
        return self.divergence is None
