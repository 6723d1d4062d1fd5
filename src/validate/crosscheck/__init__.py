"""Cross-check any model: MuJoCo's `mj_inverse` against Pinocchio's RNEA, and why they differ.

:mod:`.states` draws the seeded states, :mod:`.attribution` removes effects to explain
the gap, :mod:`.bodies` names the body and quantity a rigid-body gap comes from,
:mod:`.closed` is the closed form of a planar two-link arm, :mod:`.inverse` runs it all
and judges (one file, or MuJoCo's against Pinocchio's); :mod:`.meshes` compiles a URDF
without the meshes MuJoCo cannot decode or refuses, :mod:`.refusals` says why a model is
refused and what to do; :mod:`.erd` finds the robots of example-robot-data;
:mod:`.reading` says which library misread a body, :mod:`.toplevel` what Pinocchio's
MJCF parser drops of a file with several top-level bodies.
"""

from validate.checks import tolerances
from validate.crosscheck.attribution import EFFECTS, Gap
from validate.crosscheck.inverse import (
    QD_LIMIT,
    QDD_LIMIT,
    STATES_MAX,
    Crosscheck,
    check_options,
    run,
)
from validate.crosscheck.states import QD_MAX, QDD_MAX, STATES, model_format, sample_states

# The default bounds, kept under the names this package exported before they moved to
# their one home, validate.checks.tolerances (a user's test suite may import them here).
ATOL = tolerances.CROSSCHECK_ATOL
RTOL = tolerances.CROSSCHECK_RTOL
RTOL_WRITTEN = tolerances.CROSSCHECK_RTOL_WRITTEN

__all__ = [
    "ATOL",
    "EFFECTS",
    "QDD_LIMIT",
    "QDD_MAX",
    "QD_LIMIT",
    "QD_MAX",
    "RTOL",
    "RTOL_WRITTEN",
    "STATES",
    "STATES_MAX",
    "Crosscheck",
    "Gap",
    "check_options",
    "model_format",
    "run",
    "sample_states",
]
