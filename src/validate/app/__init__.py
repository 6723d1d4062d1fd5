"""One function per command: resolve the inputs, run, render, write the outputs, print.

The CLI (:mod:`validate.__main__`) parses arguments and calls these. Each returns the
exit status, 0 when every check passes and 1 when any fails, and raises
:class:`~validate.errors.ValidateError` for bad input before it writes anything.
Heavy imports (MuJoCo, Pinocchio, matplotlib) happen inside, once the arguments are known
to be sane, so refusals stay fast.
"""

from validate.app.compare import compare
from validate.app.crosscheck import crosscheck
from validate.app.files import EXIT_BAD_INPUT, EXIT_FAIL, EXIT_PASS
from validate.app.scenarios import (
    convergence,
    engines,
    list_scenarios,
    load_scenario,
    run_scenario,
)
from validate.app.track import track

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FAIL",
    "EXIT_PASS",
    "compare",
    "convergence",
    "crosscheck",
    "engines",
    "list_scenarios",
    "load_scenario",
    "run_scenario",
    "track",
]
