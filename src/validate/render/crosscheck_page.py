"""The cross-check's page: its answer first. With `--against`, "Same robot?" in words
with both files and their sha256; then the body-by-body finding, the gap, its
attribution (the effects the model does not have folded away), the closed form, the
checks. A FAIL's banner names the body and the value to edit, from the result's own
`differences` (:mod:`validate.crosscheck.bodies`) and `kinematics` mismatches.

Drawn from the result alone (:class:`validate.crosscheck.Crosscheck`); no physics here.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from validate import provenance
from validate.render import crosscheck_figures
from validate.render.html import advice, environment, failed_rows, json_link, unit

if TYPE_CHECKING:  # the type only: the page imports no engine
    from validate.crosscheck import Crosscheck
    from validate.crosscheck.attribution import Step

# Where each quantity is written, by the file's format: what a person edits.
_WRITTEN = {
    "mass": {"mjcf": "<inertial mass>", "urdf": "<inertial><mass value>"},
    "centre of mass": {"mjcf": "<inertial pos>", "urdf": "<inertial><origin xyz>"},
    "rotational inertia": {"mjcf": "<inertial diaginertia|fullinertia quat>",
                           "urdf": "<inertial><inertia> and its <origin rpy>"},
    "joint anchor": {"mjcf": "the body's pos and the <joint pos>",
                     "urdf": "the <joint><origin xyz>"},
    "joint axis": {"mjcf": "the <joint axis> and the body's quat",
                   "urdf": "the <joint><axis xyz> and its <origin rpy>"},
    "frame origin": {"mjcf": "the body's pos", "urdf": "the <joint><origin xyz>"},
    "frame rotation": {"mjcf": "the body's quat", "urdf": "the <joint><origin rpy>"},
    "limits": {"mjcf": "the <joint range>", "urdf": "the <joint><limit lower upper>"},
}  # fmt: skip
# A kinematic mismatch's quantity as the body-by-body comparison names it.
_AS_BODIES = {"origin": "joint anchor", "axis": "joint axis"}
# The kinematics' value units where they are not of the distance ("relative").
_UNITS = {"mass": "kg", "centre of mass": "m", "rotational inertia": "kg*m^2",
          "origin": "m", "frame origin": "m", "axis": "", "frame rotation": ""}  # fmt: skip


@dataclass(frozen=True)
class Finding:
    """What differs first, and (with two files) what to edit.

    Attributes:
        where: "body 'forearm_link' (joint elbow_joint)", or "joint elbow".
        quantity: "mass", "centre of mass", "joint axis", ...
        mujoco, pinocchio: The two values as read, with their unit.
        frame: "" for a scalar, else in which frame the values are (the file writes them
            in its own).
        cause: The likely cause the comparison names, or "".
        edit: With two files: which value to edit, in which file, to what; else "".
    """

    where: str
    quantity: str
    mujoco: str
    pinocchio: str
    frame: str
    cause: str
    edit: str


def _value(x: Any, unit_text: str) -> str:
    """A read value as text: 6 significant digits (as a converter writes), its unit."""
    shown = str(np.array2string(np.asarray(x), precision=6, separator=", "))
    shown = " ".join(shown.replace("\n", " ").split())
    return f"{shown} {unit(unit_text)}".strip()


def finding(r: Crosscheck) -> Finding | None:
    """The difference to act on: the most upstream kinematic mismatch (what moves the
    rest, :mod:`validate.crosscheck.kinematics`), with the body-by-body comparison's
    values and cause for it where it lists it; else the largest body difference; None
    when the files (or the libraries) read the same robot."""
    k = r.kinematics
    first = k.mismatches[0] if k is not None and k.mismatches else None
    d = r.differences[0] if r.differences else None
    if first is not None:
        quantity = _AS_BODIES.get(first.quantity, first.quantity)
        same = [x for x in r.differences if x.joint == first.joint and x.quantity == quantity]
        d = same[0] if same else None
        if d is None:
            u = _UNITS.get(first.quantity, "")
            frame = "" if np.ndim(first.mujoco) == 0 or first.quantity == "limits" else (
                "world frame, at q = 0" if first.configuration == 0
                else f"world frame, configuration {first.configuration}"
            )  # fmt: skip
            return _finding(r, first.subject, first.quantity, _value(first.mujoco, u),
                            _value(first.pinocchio, u), frame, "")  # fmt: skip
    if d is None:
        return None
    frame = "" if np.ndim(d.mujoco) == 0 else "world frame, at q = 0"
    where = f"body {d.body!r} (joint {d.joint})"
    mj, pin = _value(d.mujoco, d.unit), _value(d.pinocchio, d.unit)
    return _finding(r, where, d.quantity, mj, pin, frame, d.cause)


def _finding(r: Crosscheck, where: str, quantity: str, mj: str, pin: str, frame: str,
             cause: str) -> Finding:  # fmt: skip
    edit = ""
    if r.against is not None:
        a, b = Path(r.model_path).name, Path(r.against).name
        written = _WRITTEN.get(quantity, {}).get(r.model_format, "")
        at = f" ({written})" if written else ""
        to = f"{pin} in the {frame}" if frame else pin
        edit = (
            f"in {a} the {quantity} of {where}{at}, {mj} there, to {to}, as {b} has it; "
            f"or {b}'s to {mj}, if {a} is the right one"
        )
        if frame:
            edit += " (the file writes it in its own frame: convert it there)"
    return Finding(where, quantity, mj, pin, frame, cause, edit)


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
    return (
        environment()
        .get_template("crosscheck.html.j2")
        .render(
            verdict_word="PASS" if result.passed else "FAIL",
            dated=date is not None,
            r=result,
            failed=failed_rows(result.checks),
            advice=advice(result.checks, command or ""),
            finding=finding(result),
            same=same_robot(result),
            moving=[s for s in result.steps if not still(s)],
            still=[s for s in result.steps if still(s)],
            value=_value,
            environment=result.environment,
            model_name=Path(result.model_path).name,
            against_name=Path(result.against).name if result.against else "",
            provenance=provenance.collect(command=command or "", date=date or datetime.now(UTC)),
            gap_figure=crosscheck_figures.gap_figure(result),
            json_href=json_link(path, json_path) if json_path is not None else None,
        )
    )
