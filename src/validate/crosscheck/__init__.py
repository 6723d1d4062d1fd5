"""Cross-check any model: MuJoCo's `mj_inverse` against Pinocchio's RNEA, and why they differ.

:mod:`.states` draws the seeded states, :mod:`.attribution` switches effects off to
explain the gap, :mod:`.inverse` runs it all and judges; :mod:`.erd` finds the robots of
example-robot-data.
"""

from validate.crosscheck.attribution import EFFECTS, Gap
from validate.crosscheck.inverse import ATOL, RTOL, Crosscheck, run
from validate.crosscheck.states import QD_MAX, QDD_MAX, STATES, model_format, sample_states

__all__ = [
    "ATOL",
    "EFFECTS",
    "QDD_MAX",
    "QD_MAX",
    "RTOL",
    "STATES",
    "Crosscheck",
    "Gap",
    "model_format",
    "run",
    "sample_states",
]
