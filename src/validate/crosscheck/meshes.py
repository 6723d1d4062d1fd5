"""A URDF without the meshes MuJoCo cannot decode, for the dynamics comparison.

MuJoCo decodes STL, OBJ and MSH meshes; a URDF naming others (Collada `.dae`) does not
compile. Meshes matter for contacts and for inertias inferred from geometry, not for
the rigid-body dynamics of links with an `<inertial>`: the `<visual>` and `<collision>`
elements with such meshes are dropped (and listed), relative file paths made absolute
so the text compiles from anywhere. :func:`load` compiles it so, dropping one by one
the meshes MuJoCo's compiler refuses too (an ASCII STL, a mesh too thin for its volume)
and those whose file is missing (pybullet_data's kuka_iiwa/model_for_sdf.urdf names a
meshes/coarse/ folder it does not ship; Pinocchio, which opens no mesh, loads it).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from validate.crosscheck import refusals
from validate.engines import mujoco_model
from validate.errors import ValidateError

READABLE = (".stl", ".obj", ".msh")


def without_unreadable_meshes(
    path: Path, *, refused: Mapping[str, str] | None = None
) -> tuple[str, tuple[str, ...]] | None:
    """(the URDF's text without them, the meshes dropped), or None when none is dropped.

    Args:
        path: The URDF.
        refused: Meshes MuJoCo's compiler refused, by file stem (MuJoCo's name for a
            URDF's mesh) or, for a file it could not open, by the filename as written,
            with the reason; dropped too, the reason named.
    """
    refused = refused or {}
    try:
        root = refusals.xml_root(path)
    except (ET.ParseError, OSError):
        return None
    dropped = []
    for link in root.iter("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                mesh = element.find("geometry/mesh")
                name = "" if mesh is None else mesh.get("filename", "")
                if not name:
                    continue
                why = refused.get(name, refused.get(Path(name).stem))
                if why is not None or not name.lower().endswith(READABLE):
                    link.remove(element)
                    dropped.append(f"{link.get('name')}: {Path(name).name}"
                                   + (f" ({why})" if why else ""))  # fmt: skip
    # A link's visual and collision elements often name the same file: listed once.
    dropped = list(dict.fromkeys(dropped))
    if not dropped:
        return None
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((path.parent / name).resolve()))
    return ET.tostring(root, encoding="unicode"), tuple(dropped)


@dataclass(frozen=True)
class Loaded:
    """A URDF as MuJoCo compiled it for the comparison.

    Attributes:
        model: The compiled `mujoco.MjModel`.
        warnings: MuJoCo's compile warnings.
        dropped: Each visual or collision mesh dropped, "link: file" (with MuJoCo's
            reason when its compiler refused the mesh).
    """

    model: Any
    warnings: tuple[str, ...]
    dropped: tuple[str, ...]


def load(path: Path, *, package_dirs: Iterable[Path]) -> Loaded:
    """Compiles the URDF at `path` in MuJoCo without the meshes it cannot decode or refuses.

    A mesh MuJoCo's compiler refuses (it names the mesh) is dropped and the URDF compiled
    again, once per mesh; any other refusal is explained by :func:`refusals.refusal`.

    Raises:
        ValidateError: MuJoCo refuses the URDF for something other than a mesh.
    """
    refused: dict[str, str] = {}
    while True:
        stripped = without_unreadable_meshes(path, refused=refused)
        try:
            model, warnings = mujoco_model.load(
                path, package_dirs=package_dirs, text=None if stripped is None else stripped[0]
            )
            return Loaded(model, warnings, () if stripped is None else stripped[1])
        except ValidateError as exc:
            missing = _missing_mesh(path, str(exc))
            if missing is not None and missing not in refused:
                refused[missing] = "its file is missing"
                continue
            stem = _refused_mesh(path, str(exc))
            if stem is None or stem in refused:
                why = refusals.refusal(path, str(exc))
                if why is None:
                    raise
                raise ValidateError(why) from exc
            refused[stem] = _why_refused(str(exc))


def _refused_mesh(path: Path, error: str) -> str | None:
    """The stem of the URDF mesh MuJoCo's compile `error` names, if it names one.

    A link named as a mesh file is taken for the mesh: dropping that mesh leaves the
    error as it was, and the second time it is explained, not retried.
    """
    named = re.search(r"Element name '([^']*)'", error)
    if named is None:
        return None
    stems = {Path(m.get("filename", "")).stem for m in refusals.xml_root(path).iter("mesh")}
    return named[1] if named[1] in stems else None


def _missing_mesh(path: Path, error: str) -> str | None:
    """The URDF mesh filename, as written, whose file MuJoCo's compile `error` could not
    open (named as written, or made absolute by :func:`without_unreadable_meshes`)."""
    opened = re.search(r"Error opening file '([^']*)'", error)
    if opened is None:
        return None
    for mesh in refusals.xml_root(path).iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and opened[1] in (name, str((path.parent / name).resolve())):
            return name
    return None


def _why_refused(error: str) -> str:
    """MuJoCo's reason for refusing a mesh, in a few words."""
    if "ASCII" in error:
        return "an ASCII STL: MuJoCo reads binary STL only"
    if "volume is too small" in error:
        return "its volume too small for MuJoCo to give it an inertia"
    said = re.search(r"Error: (.*?)\s*Element name", error)
    return f"MuJoCo: {said[1]}" if said else "refused by MuJoCo's compiler"
