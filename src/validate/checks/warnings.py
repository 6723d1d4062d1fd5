"""MuJoCo's warnings: any warning of any MuJoCo call of the run fails the run."""

from __future__ import annotations

from validate.checks import tolerances
from validate.checks.check import Check, CheckId, make_check
from validate.checks.study import ConvergenceStudy


def mujoco_warnings(found: tuple[str, ...]) -> Check:
    """MuJoCo warnings raised by any MuJoCo call of the run.

    Args:
        found: 'mjWARN_NAME (count)' entries, then MuJoCo's warning texts, as returned by
            the MuJoCo adapter. The value counts the kinds of warning, each once however
            many runs raised it; where only texts were caught (calls whose MjData is not
            kept), it counts the distinct texts.
    """
    kinds = {w.split(" ", 1)[0] for w in found if w.startswith("mjWARN_")}
    return make_check(
        CheckId.WARNINGS,
        len(kinds) if kinds else len(dict.fromkeys(found)),
        tolerances.WARNINGS,
        meaning="MuJoCo raised no warning in any call of the run",
        detail="; ".join(found) if found else "none",
    )


def study_warnings(study: ConvergenceStudy) -> tuple[str, ...]:
    """Every warning of the convergence study's runs, each named by the variant it came from.

    Args:
        study: The study; each variant holds the distinct warnings of its runs.

    Returns:
        Entries for :func:`mujoco_warnings`, e.g. "mjWARN_BADQACC (1x) (in convergence
        'MuJoCo RK4, held at midpoints')".
    """
    return tuple(
        f"{w} (in convergence '{r.variant.label}')" for r in study.results for w in r.warnings
    )
