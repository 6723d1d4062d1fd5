"""A third reading: which library misread the file, when the two disagree on a body.

Two readings that differ cannot say which is wrong; a third can. Two are used:

- **What the file states**: a body's mass written in the file (an `<inertial>`'s mass, or
  every geom's `mass`, a `<default>` class's included, in an MJCF; a link's `<mass>` in a
  URDF), summed over the bodies each library merged on the joint, raised to `boundmass`
  as MuJoCo's compiler is documented to. The library whose mass equals it read the file
  as it states; the other misread it.
- **MuJoCo's compiler on the file as Pinocchio's parser reads it**: each known parser
  difference of the file (`engines.inertial.parser_gaps`, visual geoms) applied to the
  file's MjSpec and compiled. When a body so compiled is Pinocchio's (mass, centre of
  mass and inertia within the run's rtol), that difference is the confirmed cause, named
  on every row of the body; MuJoCo read the file as it states (or, for `settotalmass`, as
  its compiler is documented to make of it).

Neither changes a verdict: they say who misread and why, on the rows the verdict names.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

from validate.crosscheck.bodies import Difference, agree, file_causes, visual_cause
from validate.engines import inertial, pinocchio_mjcf
from validate.engines.inertial import JointBody

PIN_MJCF = "Pinocchio's MJCF parser"
PIN_URDF = "Pinocchio's URDF parser"
_INERTIAL = ("mass", "centre of mass", "rotational inertia")


def stated_masses(path: Path, fmt: str) -> dict[str, float]:
    """Body (MJCF) or link (URDF) name -> the mass the file writes for it; bodies whose
    mass comes from a geom's volume and density, or that the file cannot tell, left out
    (:func:`validate.engines.pinocchio_mjcf.stated_masses` for an MJCF)."""
    if fmt != "urdf":
        return pinocchio_mjcf.stated_masses(path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return {}
    found = {}
    for link in root.iter("link"):
        mass = link.find("inertial/mass")
        try:
            found[link.get("name", "")] = 0.0 if mass is None else float(mass.get("value", ""))
        except ValueError:
            continue
    return found


def _stated(masses: dict[str, float], names: tuple[str, ...]) -> float | None:
    if not names or any(n not in masses for n in names):
        return None
    return sum(masses[n] for n in names)


# A known parser difference: (what MuJoCo's compile leaves out to read the file as
# Pinocchio's parser does, how MuJoCo read it, pinocchio_mjcf.compiled_as's flags, the
# cause of a body).
Counterfactual = tuple[str, str, dict[str, bool], Callable[[JointBody], str]]


def _counterfactuals(path: Path, *, visual_geoms: bool) -> list[Counterfactual]:
    """The known parser differences the MJCF file at `path` has; all at once last."""
    gaps = inertial.parser_gaps(path)
    states = "as the file states"
    found: list[Counterfactual] = []
    if visual_geoms:
        found.append(("the geoms of contype = conaffinity = 0 left out", states,
                      {"visual": True}, lambda a: visual_cause(a.visual_geoms)))  # fmt: skip
    if gaps.default_mass_geoms:
        found.append(("the geom masses set in <default> classes left out (density 1000)",
                      states, {"defaulted": True}, lambda a: file_causes(a, gaps)[1]))  # fmt: skip
    if gaps.settotalmass is not None:
        total = f'<compiler settotalmass="{gaps.settotalmass:g}">'
        how = f"as its compiler is documented to make of {total}"
        found.append(("no <compiler settotalmass>", how, {"unscaled": True},
                      lambda a: file_causes(a, gaps)[0]))  # fmt: skip
    if len(found) > 1:  # a body can have several
        causes = [cause for _, _, _, cause in found]
        found.append((
            " and ".join(what for what, _, _, _ in found), found[-1][1],
            {k: v for _, _, flags, _ in found for k, v in flags.items()},
            lambda a: "; ".join(c for c in (cause(a) for cause in causes) if c),
        ))  # fmt: skip
    return found


def _value(d: Difference, of: str) -> str:
    """' as 1.5 kg' for a number; '' for a vector or matrix (the row has the values)."""
    x = d.pinocchio if of == "pinocchio" else d.mujoco
    return f" as {x:.6g} {d.unit}" if isinstance(x, float) else ""


def explain(
    differences: tuple[Difference, ...],
    mujoco_bodies: dict[str, JointBody],
    pinocchio_bodies: dict[str, JointBody],
    *,
    path: Path,
    fmt: str,
    pin_path: Path,
    pin_fmt: str,
    rtol: float,
) -> tuple[Difference, ...]:
    """The differences with `reading` (who misread) and, where confirmed, `cause` set."""
    if not differences:
        return differences
    pin = PIN_MJCF if pin_fmt == "mjcf" else PIN_URDF
    same = path == pin_path
    confirmed: dict[str, tuple[str, str, str]] = {}  # joint -> (what, how, cause)
    wrong = {d.joint for d in differences if d.quantity in _INERTIAL}
    if same and fmt == "mjcf" and wrong:
        visual = any(mujoco_bodies[j].visual_geoms for j in wrong)
        for what, how, flags, cause_of in _counterfactuals(path, visual_geoms=visual):
            bodies = pinocchio_mjcf.compiled_as(path, **flags)
            for joint in sorted(wrong - set(confirmed)):
                if bodies is not None and agree(bodies[joint], pinocchio_bodies[joint], rtol):
                    confirmed[joint] = (what, how, cause_of(mujoco_bodies[joint]))
    mine, theirs = stated_masses(path, fmt), stated_masses(pin_path, pin_fmt)
    out = []
    for d in differences:
        a, b = mujoco_bodies[d.joint], pinocchio_bodies[d.joint]
        if d.joint in confirmed and d.quantity in _INERTIAL:
            what, how, cause = confirmed[d.joint]
            value = _value(d, "pinocchio")
            reading = (
                f"{pin} read it{value}{',' if value else ''} as MuJoCo's compiler does with "
                f"{what}; MuJoCo read it{_value(d, 'mujoco')} {how}"
            )
            cause = cause or d.cause
            out.append(dataclasses.replace(d, reading=reading, cause=cause, confirmed=True))
            continue
        if d.quantity == "mass":
            said = _by_mass(a, b, mine, theirs, pin=pin, same=same, rtol=rtol)
            out.append(dataclasses.replace(d, reading=said))
            continue
        out.append(d)
    return tuple(out)


def _by_mass(
    a: JointBody,
    b: JointBody,
    mine: dict[str, float],
    theirs: dict[str, float],
    *,
    pin: str,
    same: bool,
    rtol: float,
) -> str:
    """Who read the mass the file states, when one of them did."""
    # Pinocchio's merged bodies are the file's links (URDF) or bodies (MJCF) by name;
    # MuJoCo's are its own, with welded links it fused (URDF) missing from the names.
    stated_mj = _stated(mine, b.bodies if same else a.bodies) or _stated(mine, a.bodies)
    stated_pin = _stated(theirs, b.bodies)
    # Within the run's rtol of the mass, as the body comparison (round-off at least).
    bound = max(rtol, 1e-12) * max(abs(a.mass), abs(b.mass))
    mj_ok = stated_mj is not None and abs(a.mass - stated_mj) <= bound
    pin_ok = stated_pin is not None and abs(b.mass - stated_pin) <= bound
    file = "the file states" if same else "its file states"
    if mj_ok and not pin_ok:
        return f"{pin} read it as {b.mass:.6g} kg; MuJoCo read it as {file} ({a.mass:.6g} kg)"
    if pin_ok and not mj_ok:
        return f"MuJoCo read it as {a.mass:.6g} kg; {pin} read it as {file} ({b.mass:.6g} kg)"
    if mj_ok and pin_ok and not same:
        return "each library read its file as it states: the two files state different masses"
    return ""
