"""Progress of long work, as a callback the lower layers call and never draw.

A loop that can take more than a couple of seconds (the example-robot-data sweep, the
side by side's runs, the convergence study, a scenario's reruns) takes a keyword-only
`progress` callback and calls it as `progress(what, done, total)`: what is running now
(a robot's name, "rk4 dt = 0.5 ms"), how many of `total` items are done. The default,
:func:`none`, does nothing; the commands (`validate.app.progress`) pass one that draws a
bar on stderr, and only on a terminal. So nothing below `app` imports a progress library,
and no progress ever reaches stdout, a JSON file or a redirected stderr.
"""

from __future__ import annotations

from typing import Protocol


class Progress(Protocol):
    def __call__(self, what: str, done: int, total: int) -> None: ...


def none(what: str, done: int, total: int) -> None:
    """The default progress: nothing shown."""
