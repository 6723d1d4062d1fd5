"""Stability: every MuJoCo simulation of the run went through, none diverged or was reset.

A run that diverges is reset by MuJoCo to the model's reference state at t = 0 (with a
warning such as mjWARN_BADQACC), or leaves NaN behind; what follows is not the run asked
for. :class:`~validate.engines.runs.Rollout` finds where (its `divergence`) and holds NaN
from there on, so the checks that read the run fail on non-finite values; this check says
which run it was, when it went wrong and what MuJoCo said.

The runs judged are the run itself, its reruns at dt/2 and dt/4 (solution verification)
and every run of the convergence study (each variant at each of its timesteps).
"""

from __future__ import annotations

from collections.abc import Sequence

from validate.checks import tolerances
from validate.checks.check import Check, CheckId, make_check
from validate.checks.convergence import ConvergenceStudy
from validate.checks.stage import Evidence
from validate.engines.runs import Divergence

# A named run and where it diverged (None: it went through).
Run = tuple[str, Divergence | None]


def simulation_stable(runs: Sequence[Run]) -> Check:
    """The number of runs that diverged or were reset by MuJoCo; none may be.

    Args:
        runs: Each run's name (which run, at which dt) and its divergence, None if stable.
    """
    unstable = [(name, d) for name, d in runs if d is not None]
    if unstable:
        detail = f"{len(unstable)} of {len(runs)} runs unstable: " + "; ".join(
            f"{name} {d.describe()}" for name, d in unstable
        )
    else:
        detail = f"all {len(runs)} runs went through without a reset or a non-finite state"
    return make_check(
        CheckId.STABLE,
        len(unstable),
        tolerances.STABLE,
        meaning="no MuJoCo simulation of the run diverged or was reset by MuJoCo",
        detail=detail,
    )


def evidence_runs(evidence: Evidence) -> list[Run]:
    """The run at the scenario's dt and its reruns at dt/2 and dt/4."""
    sc = evidence.scenario
    found: list[Run] = [
        (f"the run ({sc.integrator}, dt = {sc.dt:g} s)", evidence.rollout.divergence)
    ]
    found += [(f"the rerun at dt = {r.dt:g} s", r.rollout.divergence) for r in evidence.reruns]
    return found


def study_runs(study: ConvergenceStudy) -> list[Run]:
    """Every run of the convergence study: each variant at each of its timesteps."""
    found: list[Run] = []
    for r in study.results:
        # A study made without divergences (none recorded) counts its runs as stable.
        divergences = r.divergences or (None,) * len(study.dts)
        found += [
            (f"convergence '{r.variant.label}' at dt = {dt:g} s", d)
            for dt, d in zip(study.dts, divergences, strict=True)
        ]
    return found
