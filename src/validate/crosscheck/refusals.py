"""Why the cross-check refuses a model, in one line that says what is wrong and what to do.

MuJoCo's compiler stops at the first element it cannot take and says so in its own terms
("mass and inertia of moving bodies must be larger than mjMINVAL", with its hint where it
gives one: "use 'balanceinertia' to fix"); Pinocchio takes more (massless links between
the axes of a ball-like joint). A refusal gives MuJoCo's error first, with the element and
line it names, then the file's other defects read from the URDF itself (every link at
fault, the condition and by how much), then the fix. A model without joints is refused
as what it is (an empty file, links welded to the world).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from validate.checks import tolerances


def xml_root(path: Path) -> ET.Element:
    """The root element of the XML file at `path`, whitespace before `<?xml` allowed
    (both MuJoCo and Pinocchio read such files; the XML standard does not).

    Raises:
        ET.ParseError, OSError: not XML, or unreadable.
    """
    return ET.fromstring(path.read_bytes().lstrip())


def _static_links(root: ET.Element) -> set[str]:
    """The links welded to the root link by fixed joints only: MuJoCo fuses them into
    its world, and takes any inertia there."""
    parent = {
        child.get("link"): (j.get("type", "fixed"), j.find("parent"))
        for j in root.iter("joint")
        if (child := j.find("child")) is not None
    }
    static = set()
    for link in root.iter("link"):
        name, fixed = link.get("name"), True
        seen: set[str | None] = set()
        while name in parent and name not in seen and fixed:
            seen.add(name)
            kind, up = parent[name]
            fixed = kind == "fixed"
            name = None if up is None else up.get("link")
        if fixed:
            static.add(str(link.get("name")))
    return static


def inertia_defects(path: Path) -> tuple[str, ...]:
    """Each URDF link whose <inertia> no rigid body can have: which link, which
    condition, by how much. Used to explain MuJoCo's refusal to compile it.

    A rotational inertia about the centre of mass has positive principal moments
    A, B, C, and each at most the sum of the other two (A + B >= C: the triangle
    inequality of the second moments of a mass distribution), both judged within the
    round-off of the eigenvalues (tolerances.INERTIA_ROUNDOFF_RTOL of the largest): a
    thin plate's A + B = C, written exactly, computes 5.55e-17 short. Links MuJoCo
    fuses into its world (welded to the root) are not judged: it takes them as they are.
    """
    try:
        root = xml_root(path)
    except (ET.ParseError, OSError):
        return ()
    static = _static_links(root)
    found = []
    for link in root.iter("link"):
        if link.get("name") in static:
            continue
        inertia = link.find("inertial/inertia")
        mass = link.find("inertial/mass")
        if inertia is None or mass is None or float(mass.get("value", "0")) <= 0:
            continue
        v = {
            key: float(inertia.get(key, "0")) for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        }
        tensor = np.array([[v["ixx"], v["ixy"], v["ixz"]],
                           [v["ixy"], v["iyy"], v["iyz"]],
                           [v["ixz"], v["iyz"], v["izz"]]])  # fmt: skip
        moments = np.linalg.eigvalsh(tensor)
        shown = ", ".join(f"{m:.6g}" for m in moments)
        roundoff = tolerances.INERTIA_ROUNDOFF_RTOL * float(np.abs(moments).max())
        if moments[0] <= roundoff:
            found.append(f"link {link.get('name')!r}: principal moments ({shown}) kg*m^2, "
                         f"the smallest not positive")  # fmt: skip
        elif moments[0] + moments[1] < moments[2] - roundoff:
            short = moments[2] - moments[0] - moments[1]
            found.append(f"link {link.get('name')!r}: principal moments ({shown}) kg*m^2 "
                         f"violate A + B >= C by {short:.3g} kg*m^2")  # fmt: skip
    return tuple(found)


def massless_moving_links(path: Path) -> tuple[str, ...]:
    """Each URDF link a movable joint carries that has no mass or no rotational inertia:
    which link, on which joint, what it lacks. Used to explain MuJoCo's refusal
    ("mass and inertia of moving bodies must be larger than mjMINVAL"); Pinocchio
    accepts such links (the massless links between the axes of a ball-like hip, say).
    """
    try:
        root = xml_root(path)
    except (ET.ParseError, OSError):
        return ()
    carried = {
        child.get("link"): joint.get("name")
        for joint in root.iter("joint")
        if joint.get("type", "fixed") != "fixed" and (child := joint.find("child")) is not None
    }
    found = []
    for link in root.iter("link"):
        name = link.get("name")
        if name not in carried:
            continue
        mass = link.find("inertial/mass")
        inertia = link.find("inertial/inertia")
        if link.find("inertial") is None:
            lacks = "has no <inertial>"
        elif mass is None or float(mass.get("value", "0")) <= 0:
            lacks = "has mass 0"
        elif inertia is None or all(float(inertia.get(k, "0")) == 0 for k in ("ixx", "iyy", "izz")):
            lacks = "has inertia 0"
        else:
            continue
        found.append(f"link {name!r} (on joint {carried[name]!r}) {lacks}")
    return tuple(found)


def link_count(path: Path) -> int:
    """The URDF's <link> elements (0 when it does not parse)."""
    try:
        return len(xml_root(path).findall("link"))
    except (ET.ParseError, OSError):
        return 0


def no_joints(path: Path, fmt: str, *, bodies: int) -> str:
    """Why a model without joints is refused, and what to pass instead.

    Args:
        path: The model file.
        fmt: "urdf" or "mjcf".
        bodies: MuJoCo's compiled bodies besides the world (a URDF's links are counted
            in the file instead: MuJoCo fuses the links welded to the world into it).
    """
    if fmt == "urdf":
        bodies = link_count(path)
    kind = "link" if fmt == "urdf" else "body"
    if bodies == 0:
        empty = (
            "<robot>, such as a xacro stub"
            if fmt == "urdf"
            else "<worldbody>, such as a file models <include>"
        )
        what = f" and no {kind} (an empty {empty})"
    else:
        what = f": its {bodies} {kind}{'' if bodies == 1 else 's'} "
        what += f"{'is' if bodies == 1 else 'are'} welded to the world"
        if fmt == "urdf":
            what += " (MuJoCo gives a URDF's root link no floating joint)"
    return (
        f"model file {path} has no joints{what}, so there are no joint torques to compare; "
        "pass a model with at least one hinge or slide joint"
    )


def mujoco_error(error: str) -> tuple[str, str, str] | None:
    """(MuJoCo's message with its hint, the element it names, "line L" or ""), read from
    a compile error's text; None when it names no element."""
    said = re.search(r"(?:XML )?Error: (.*?)\s*Element( name)? '([^']*)'(?:, id \d+)?"
                     r"(?:, line (\d+))?", error)  # fmt: skip
    if said is None:
        return None
    kind = "element" if said[2] else "<" + said[3] + ">"
    element = f"{kind} {said[3]!r}" if said[2] else kind
    return said[1].rstrip(" ;:,"), element, f"line {said[4]}" if said[4] else ""


def refusal(path: Path, error: str) -> str | None:
    """One line on why MuJoCo refuses to compile the URDF at `path` and what to do:
    MuJoCo's own error and the element (and line) it names, then the file's other
    defects read from its inertials, then the fix; None when MuJoCo's `error` names no
    element and the inertials show no defect."""
    said = mujoco_error(error)
    defects, massless = inertia_defects(path), massless_moving_links(path)
    if said is None and not defects and not massless:
        return None
    if said is None:
        message, element, line = "", "", ""
        head = f"model file {path} does not compile in MuJoCo"
    else:
        message, element, line = said
        head = _compile_error(path, said)
    named = element.removeprefix("element ")
    judged = {d.split(":")[0] for d in defects}  # a link with mass but inertia 0: once
    found = [*defects, *(m for m in massless if m.split(" (on joint")[0] not in judged)]
    mine = [d for d in found if named and d.startswith(f"link {named}")]
    others = [d for d in found if d not in mine]
    if mine:
        head += f": {mine[0]}"
    if others:
        head += f"; {'the file also has' if said else 'the file has'}: {others[0]}{_more(others)}"
    inertia = "A + B >= C" in message or "eigenvalues" in message or (not said and defects)
    if inertia:
        fix = ("fix the URDF's <inertia>, or let MuJoCo make it possible with "
               '<mujoco><compiler balanceinertia="true"/></mujoco> in the <robot>')  # fmt: skip
    elif "mjMINVAL" in message or (not said and massless):
        fix = (
            "give each moving link an <inertial> with a positive mass and inertia (Pinocchio "
            'accepts them), or let MuJoCo bound them with <mujoco><compiler boundmass="1e-6" '
            'boundinertia="1e-9"/></mujoco> in the <robot> (the cross-check then measures '
            "what that adds)"
        )
    else:
        fix = _correct(element, line)
    return f"{head}; {fix}"


def mjcf_refusal(path: Path, error: str) -> str | None:
    """One line on why MuJoCo refuses to compile the MJCF at `path` and what to do: its
    own error, the element (and line) it names, then the fix; None when it names none."""
    said = mujoco_error(error)
    if said is None:
        return None
    return f"{_compile_error(path, said)}; {_correct(said[1], said[2])}"


def _compile_error(path: Path, said: tuple[str, str, str]) -> str:
    message, element, line = said
    where = f"{element}, {line}" if line else element
    return f"model file {path} does not compile in MuJoCo: {message} ({where})"


def _correct(element: str, line: str) -> str:
    return f"correct {element}{f' at {line}' if line else ''} in the file"


def _more(found: tuple[str, ...] | list[str]) -> str:
    return f" (and {len(found) - 1} more links)" if len(found) > 1 else ""
