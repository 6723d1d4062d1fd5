"""The commands' progress bar: tqdm on stderr, on a terminal only (docs/report.md).

`bar()` yields a :class:`validate.progress.Progress` callback for the loops below; it
draws what is running, k/N and the elapsed time, and draws nothing at all when stderr is
not a terminal (redirected, piped, captured by a test), so output files and pipes stay
as they were.
"""

from __future__ import annotations

import shutil
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from validate.progress import Progress


@contextmanager
def bar(command: str) -> Iterator[Progress]:
    """A progress callback for `command`'s long work; the bar is cleared at the end."""
    if not sys.stderr.isatty():
        from validate.progress import none

        yield none
        return
    from tqdm import tqdm  # only on a terminal: the import costs ~30 ms

    size = shutil.get_terminal_size()
    shown = tqdm(
        total=0, file=sys.stderr, leave=False, delay=1,  # no empty bar before the first item
        # A terminal that reports no size (0 x 0: a fresh pty) gets 80 x 24; tqdm would
        # draw nothing there.
        ncols=size.columns, nrows=size.lines,
        bar_format="{desc}  {n}/{total} |{bar:20}| {elapsed}",
    )  # fmt: skip

    def progress(what: str, done: int, total: int) -> None:
        shown.total = total
        shown.n = done
        shown.set_description_str(f"{command}: {what}", refresh=False)
        shown.refresh()

    # One long item (MuJoCo Warp's batched runs, minutes on a CPU) still shows its clock.
    stop = threading.Event()

    def tick() -> None:
        while not stop.wait(1.0):
            if shown.total:
                shown.refresh()

    clock = threading.Thread(target=tick, daemon=True)
    clock.start()
    try:
        yield progress
    finally:
        stop.set()
        clock.join()
        shown.close()
