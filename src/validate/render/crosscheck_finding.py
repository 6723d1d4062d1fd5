"""What a cross-check found first, and (with two files) what to edit: the page's banner
and the terminal both say it (:mod:`validate.render.crosscheck_page`,
:mod:`validate.render.text`). From the result's own `differences`
(:mod:`validate.crosscheck.bodies`) and `kinematics` mismatches; no physics here."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from validate.render.typeset import unit

if TYPE_CHECKING:  # the type only: no engine is imported
    from validate.crosscheck import Crosscheck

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


def value(x: Any, unit_text: str) -> str:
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
            return _finding(r, first.subject, first.quantity, value(first.mujoco, u),
                            value(first.pinocchio, u), frame, "")  # fmt: skip
    if d is None:
        return None
    frame = "" if np.ndim(d.mujoco) == 0 else "world frame, at q = 0"
    where = f"body {d.body!r} (joint {d.joint})"
    mj, pin = value(d.mujoco, d.unit), value(d.pinocchio, d.unit)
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
