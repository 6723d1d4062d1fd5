"""example-robot-data's robots, found in the installed package's data (no network).

example-robot-data 6.0 on PyPI is data only (no Python module): its URDFs sit under
the install prefix, `share/example-robot-data/robots/`, where the prefix is
`sys.prefix` or, for the cmeel-built wheel, `site-packages/cmeel.prefix`. A robot is
named by its URDF's file stem, e.g. "double_pendulum_simple".
"""

from __future__ import annotations

import difflib
import sys
from importlib import metadata
from pathlib import Path

from validate.errors import ValidateError

_ROBOTS = Path("share") / "example-robot-data" / "robots"


def robots_dir() -> Path:
    """The robots folder of the installed example-robot-data.

    Raises:
        ValidateError: when the package's data is not installed.
    """
    candidates = [Path(sys.prefix) / _ROBOTS]
    try:
        dist = metadata.distribution("example-robot-data")
        candidates.append(Path(str(dist.locate_file(Path("cmeel.prefix") / _ROBOTS))))
    except metadata.PackageNotFoundError:
        pass
    for folder in candidates:
        if folder.is_dir():
            return folder
    raise ValidateError(
        "example-robot-data is not installed (looked in "
        f"{', '.join(str(c) for c in candidates)}); pip install example-robot-data"
    )


def package_dirs() -> tuple[Path, ...]:
    """Folders holding the ROS packages example-robot-data's URDFs name."""
    # share/ holds example-robot-data/...; robots/ holds packages some URDFs name by
    # their own name (package://b1_description/...).
    try:
        return (robots_dir().parent.parent, robots_dir())
    except ValidateError:
        return ()


def models() -> dict[str, Path]:
    """URDF name -> file, for every URDF the package ships, each reachable by a name.

    A name is the file's stem ("double_pendulum_simple"). Where two packages ship the
    same stem (anymal_b_simple's and anymal_c_simple's anymal.urdf) each is also named
    by its package, "anymal_c_simple/anymal"; the bare stem stays the first in order.
    """
    paths = sorted(robots_dir().rglob("*.urdf"))
    stems: dict[str, list[Path]] = {}
    for path in paths:
        stems.setdefault(path.stem, []).append(path)
    found: dict[str, Path] = {}
    for stem, same in stems.items():
        found[stem] = same[0]
        if len(same) > 1:
            for path in same:
                package = path.relative_to(robots_dir()).parts[0].removesuffix("_description")
                found[f"{package}/{stem}"] = path
    return found


def find(name: str) -> Path:
    """The URDF called `name`, e.g. "double_pendulum_simple".

    Raises:
        ValidateError: an unknown name; the message, one line, names at most three
            alike and how to list them all.
    """
    known = models()
    if name not in known:
        # The names holding it (quadrotor: quadrotor_base), else those spelt alike.
        near = [k for k in sorted(known) if name.lower() in k.lower()]
        near = near or difflib.get_close_matches(name, sorted(known), n=3)
        hint = f" (did you mean {', '.join(map(repr, near[:3]))}?)" if near else ""
        raise ValidateError(
            f"example-robot-data has no URDF named {name!r}{hint}; `python -m validate "
            f"crosscheck --erd list` lists all {len(known)}"
        )
    return known[name]
