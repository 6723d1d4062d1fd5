"""What the engines' native code writes to file descriptor 2 (urdfdom's parse errors,
Warp's kernel messages), held while a call runs: the harness says what went wrong in
its own one line, so the libraries' lines are shown only where asked."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator


@contextlib.contextmanager
def native_stderr_held(*, shown_on_error: bool = True) -> Iterator[None]:
    """Holds what is written to file descriptor 2 (by Python or native code) while the
    block runs; shows it on stderr, once fd 2 is restored, only if the block raises and
    `shown_on_error` (False: the caller's error carries the library's own message)."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        try:
            yield
        except BaseException:
            sys.stderr.flush()  # Python's buffered text belongs to the held file too
            os.dup2(saved, 2)
            if shown_on_error:
                held.seek(0)
                sys.stderr.write(held.read().decode(errors="replace"))
                sys.stderr.flush()
            raise
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
