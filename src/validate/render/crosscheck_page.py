"""The cross-check's page: its answer first. With `--against`, "Same robot?" in words
with both files and their sha256; then the body-by-body finding, the gap, its
attribution (the effects the model does not have folded away), the closed form, the
checks. A FAIL's banner names the body and the value to edit, from the result's own
`differences` (:mod:`validate.crosscheck.bodies`) and `kinematics` mismatches.

Drawn from the result alone (:class:`validate.crosscheck.Crosscheck`); no physics here.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from validate.render import crosscheck_figures
from validate.render.crosscheck_finding import finding, value
from validate.render.html import checks_page, libraries

if TYPE_CHECKING:  # the type only: the page imports no engine
    from validate.crosscheck import Crosscheck
    from validate.crosscheck.attribution import Step


def same_robot(r: Crosscheck) -> dict[str, Any] | None:
    """With two files: whether they are the same robot, in words, with both files and
    both sha256; None for one file."""
    if r.against is None:
        return None
    k = r.kinematics
    kinematics_agree = k is None or k.agree
    torques_agree = r.remaining.max <= r.bound
    if kinematics_agree and torques_agree:
        compared = f"all {k.compared} quantities compared" if k is not None else "the bodies"
        why = (
            f"The two files are the same robot: {compared} (joints, frames, masses, "
            "inertias, limits) are within their bounds, and with every effect removed the "
            f"joint torques agree within {r.bound:.3g} N·m ({r.remaining.max:.3g} N·m apart)"
        )
    else:
        torques = (
            f"the joint torques agree within {r.bound:.3g} N·m, though"
            if torques_agree
            else f"with every effect removed the joint torques differ by "
            f"{r.remaining.max:.3g} N·m (bound {r.bound:.3g} N·m)"
        )
        robots = "" if k is None or k.agree else f"{k.mismatches[0].short()}; "
        why = f"The two files are not the same robot: {robots}{torques}"
    files = [
        ("MuJoCo", r.model_path, r.model_format, r.environment.model_sha256),
        ("Pinocchio", r.against, r.against_format, r.against_sha256 or ""),
    ]
    return {"same": kinematics_agree and torques_agree, "why": why, "files": files}


def still(step: Step) -> bool:
    """An effect the model does not have: removing it moves no torque and no gap."""
    return not step.explains and step.torque == step.moves_alone == step.moves_in_turn == 0


def page(
    result: Crosscheck,
    path: Path,
    *,
    json_path: Path | None,
    command: str | None = None,
    date: datetime | None = None,
) -> str:
    """The page (see the module), as HTML for writing at `path`."""
    return checks_page(
        "crosscheck.html.j2", result, path, json_path=json_path, command=command or "",
        date=date or datetime.now(UTC), dated=date is not None,
        libraries=libraries(result.environment),
        r=result,
        finding=finding(result),
        same=same_robot(result),
        moving=[s for s in result.steps if not still(s)],
        still=[s for s in result.steps if still(s)],
        value=value,
        model_name=Path(result.model_path).name,
        against_name=Path(result.against).name if result.against else "",
        gap_figure=crosscheck_figures.gap_figure(result),
    )  # fmt: skip
