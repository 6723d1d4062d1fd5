"""Where the numbers came from: versions, the model file's hash; for a page also the
command, the date and the harness's git commit."""

from __future__ import annotations

import hashlib
import platform
import subprocess
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numpy as np

import validate

# The harness's source tree, when it runs from a clone (editable install).
_PACKAGE_DIR = Path(validate.__file__).resolve().parent


@dataclass(frozen=True)
class Environment:
    """Where the numbers came from."""

    validate: str
    python: str
    numpy: str
    mujoco: str
    pinocchio: str
    platform: str
    model_path: str
    model_sha256: str


def sha256(path: Path) -> str:
    """The file's SHA-256, hex."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def environment(model_path: Path) -> Environment:
    """Versions and the model file's hash."""
    return Environment(
        validate=validate.__version__,
        python=platform.python_version(),
        numpy=np.__version__,
        mujoco=metadata.version("mujoco"),
        pinocchio=metadata.version("pin"),
        platform=f"{platform.system()} {platform.machine()}",
        model_path=str(model_path),
        model_sha256=sha256(model_path),
    )


@dataclass(frozen=True)
class Provenance:
    """What the page adds to Results.environment.

    Attributes:
        command: The command line that made the run.
        date: When the run was made, in UTC, e.g. "2025-01-31 14:05:09 UTC".
        git: Commit of the harness's source tree, "+ local changes" when it differs
            from that commit; None when the harness does not run from a git clone.
        jinja2: jinja2's version.
    """

    command: str
    date: str
    git: str | None
    jinja2: str


def collect(*, command: str, date: datetime) -> Provenance:
    return Provenance(
        command=command,
        date=date.astimezone(UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
        git=git_commit(_PACKAGE_DIR),
        jinja2=metadata.version("jinja2"),
    )


def git_commit(package_dir: Path) -> str | None:
    """HEAD of the clone that holds `package_dir` as its src/validate, else None.

    An installed wheel that happens to sit inside some other repository (a venv in a
    project folder) must not report that repository's commit, hence the layout test.
    Never raises: without git, or outside a clone, there is simply no commit.
    """
    top = _git(package_dir, "rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() / "src" / "validate" != package_dir:
        return None
    head = _git(package_dir, "rev-parse", "HEAD")
    if head is None:
        return None
    changed = _git(Path(top), "status", "--porcelain", "--untracked-files=no", "--",
                   "src", "models", "pyproject.toml")  # fmt: skip
    return head + (" + local changes" if changed else "")


def _git(cwd: Path, *args: str) -> str | None:
    try:
        proc = subprocess.run(
            ["git", *args], cwd=cwd, capture_output=True, text=True, timeout=10, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return proc.stdout.strip() if proc.returncode == 0 else None
