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
