"""A URDF without the meshes MuJoCo cannot decode, for the dynamics comparison.

MuJoCo decodes STL, OBJ and MSH meshes; a URDF naming others (Collada `.dae`) does not
compile. Meshes matter for contacts and for inertias inferred from geometry, not for
the rigid-body dynamics of links with an `<inertial>`: the `<visual>` and `<collision>`
elements with such meshes are dropped (and listed), relative file paths made absolute
so the text compiles from anywhere.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

READABLE = (".stl", ".obj", ".msh")


def without_unreadable_meshes(path: Path) -> tuple[str, tuple[str, ...]] | None:
    """(the URDF's text without them, the meshes dropped), or None when none is dropped."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return None
    dropped = []
    for link in root.iter("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                mesh = element.find("geometry/mesh")
                name = "" if mesh is None else mesh.get("filename", "")
                if name and not name.lower().endswith(READABLE):
                    link.remove(element)
                    dropped.append(f"{link.get('name')}: {Path(name).name}")
    if not dropped:
        return None
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((path.parent / name).resolve()))
    return ET.tostring(root, encoding="unicode"), tuple(dropped)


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
