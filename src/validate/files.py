"""Writing outputs safely: a file is replaced only by a complete new one."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from validate.errors import ValidateError


def ensure_writable_dir(folder: Path) -> None:
    """Creates `folder` if needed and proves it can be written, before any work is done.

    Raises:
        ValidateError: when the folder cannot be created or written.
    """
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise ValidateError(
            f"cannot write to output directory {folder}: {exc.strerror}; choose another with --out"
        ) from None


def write_atomic(path: Path, text: str) -> None:
    """Writes `text` to `path` through a temporary file in the same folder and a rename.

    An interrupted run leaves either the old file or the new one, never half of one.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # mkstemp makes the file private (0600); give it the mode an ordinary write would.
        os.fchmod(fd, path.stat().st_mode & 0o777 if path.exists() else _default_mode())
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _default_mode() -> int:
    """0666 less the process's umask, as open() would create a file."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask
