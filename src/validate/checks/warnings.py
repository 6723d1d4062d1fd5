"""MuJoCo's warnings: any warning of any MuJoCo call of the run fails the run."""

from __future__ import annotations

from validate.checks import tolerances
from validate.checks.check import Check, CheckId, make_check


def mujoco_warnings(found: tuple[str, ...]) -> Check:
    """MuJoCo warnings raised by any MuJoCo call of the run.

    Args:
        found: 'mjWARN_NAME (count)' entries, then MuJoCo's warning texts, as returned by
            the MuJoCo adapter. The value counts the kinds of warning; where only texts were
            caught (calls whose MjData is not kept), it counts the distinct texts.
    """
    kinds = [w for w in found if w.startswith("mjWARN_")]
    return make_check(
        CheckId.WARNINGS,
        len(kinds) if kinds else len(found),
        tolerances.WARNINGS,
        meaning="MuJoCo raised no warning in any call of the run",
        detail="; ".join(found) if found else "none",
    )
