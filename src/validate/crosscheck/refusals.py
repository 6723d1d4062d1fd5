"""Why the cross-check refuses a model, in one line that says what is wrong and what to do.

MuJoCo's compiler stops at the first link it cannot take and says so in its own terms
("mass and inertia of moving bodies must be larger than mjMINVAL"); Pinocchio takes more
(massless links between the axes of a ball-like joint). These read the URDF itself to
name every link at fault, the condition and by how much. A model without joints is
refused as what it is (an empty file, links welded to the world).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np


def inertia_defects(path: Path) -> tuple[str, ...]:
    """Each URDF link whose <inertia> no rigid body can have: which link, which
    condition, by how much. Used to explain MuJoCo's refusal to compile it.

    A rotational inertia about the centre of mass has positive principal moments
    A, B, C, and each at most the sum of the other two (A + B >= C: the triangle
    inequality of the second moments of a mass distribution).
    """
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return ()
    found = []
    for link in root.iter("link"):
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
        if moments[0] <= 0:
            found.append(f"link {link.get('name')!r}: principal moments ({shown}) kg*m^2, "
                         f"the smallest not positive")  # fmt: skip
        elif moments[0] + moments[1] < moments[2]:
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
        root = ET.parse(path).getroot()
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
        return len(ET.parse(path).getroot().findall("link"))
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
        empty = "<robot>, such as a xacro stub" if fmt == "urdf" else "<worldbody>"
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


def refusal(path: Path, error: str) -> str | None:
    """One line on why MuJoCo refuses to compile the URDF at `path` and what to do, from
    the URDF's inertials; None when they do not explain MuJoCo's `error` text."""
    defects = inertia_defects(path)
    if defects:
        return (
            f"model file {path} has an inertia no rigid body can have, which MuJoCo refuses: "
            f"{defects[0]}{_more(defects)}; fix the URDF's <inertia>"
        )
    massless = massless_moving_links(path)
    if "mjMINVAL" not in error or not massless:
        return None
    # The link MuJoCo names first, then the others in the file's order.
    named = re.search(r"Element name '([^']*)'", error)
    first = next((m for m in massless if named and m.startswith(f"link {named[1]!r}")), massless[0])
    return (
        f"model file {path} has links that move but have no mass or inertia, which MuJoCo "
        f"refuses (Pinocchio accepts them): {first}{_more(massless)}; give each an "
        "<inertial> with a positive mass and inertia, or let MuJoCo bound them with "
        '<mujoco><compiler boundmass="1e-6" boundinertia="1e-9"/></mujoco> in the <robot> '
        "(the cross-check then measures what that adds)"
    )


def _more(found: tuple[str, ...]) -> str:
    return f" (and {len(found) - 1} more links)" if len(found) > 1 else ""
