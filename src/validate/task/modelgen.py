"""An MJCF model of the scenario's arm, written from one template.

`python -m validate run SCENARIO.toml` without `--model` simulates the arm the scenario
declares: its [arm] parameters l1, l2, m1, m2, g are written into
templates/twolink.xml.template (the structure of models/twolink.xml: two z hinges,
point masses at joint 2 and at the `end_effector` site, gravity along -y, everything
the book does not have switched off). The file lands next to the results, and its path
and sha256 go into the results' environment like any other model's. The model audit
then reads the parameters back from the compiled model, so a template error fails it.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from string import Template

from validate import outputs
from validate.task.scenario import Scenario

_MJCF_INTEGRATORS = {"euler": "Euler", "implicitfast": "implicitfast", "rk4": "RK4"}
# MuJoCo rejects a moving body without inertia, so each point mass m carries a diagonal
# pseudo-inertia of this share of m l^2 (l the shorter link), rounded down to a power of
# ten: it adds I alpha to torques of m l^2 alpha, so at most 1e-12 of them at any mass and
# length scale, ten times under the model audit's point-mass limit (1e-11 m l^2). Example
# 3A's 2.268 and 4.535 kg on 1 m links get 1e-12 kg*m^2, as models/twolink.xml has.
PSEUDO_INERTIA_RATIO = 1e-12
# MuJoCo's compiler rejects a moving body whose inertia is below mjMINVAL [kg*m^2]. On an
# arm with m l^2 < 1e-3 kg*m^2 this floor, not the ratio, sets the pseudo-inertia; below
# 1e-4 kg*m^2 it exceeds the audit's point-mass limit, and the audit says so.
MJMINVAL = 1e-15


def pseudo_inertia(mass: float, length: float) -> float:
    """The diagonal inertia [kg*m^2] written for a point mass [kg] on an arm whose shorter
    link is `length` [m]: PSEUDO_INERTIA_RATIO m l^2 rounded down to a power of ten, and
    no less than MuJoCo accepts (MJMINVAL)."""
    decade = 10.0 ** math.floor(math.log10(PSEUDO_INERTIA_RATIO * mass * length**2))
    return max(decade, MJMINVAL)


def _number(x: float) -> str:
    """Shortest decimal that parses back to the same float64 (repr), so nothing rounds."""
    return repr(float(x))


def render(scenario: Scenario) -> str:
    """The MJCF text of the scenario's arm, with its timestep and integrator."""
    template = (resources.files("validate.task") / "templates" / "twolink.xml.template").read_text(
        "utf-8"
    )
    arm = scenario.arm
    return Template(template).substitute(
        marker=outputs.MODEL_MARKER,
        scenario=scenario.name,
        l1=_number(arm.l1),
        l2=_number(arm.l2),
        m1=_number(arm.m1),
        m2=_number(arm.m2),
        i1=_number(pseudo_inertia(arm.m1, min(arm.l1, arm.l2))),
        i2=_number(pseudo_inertia(arm.m2, min(arm.l1, arm.l2))),
        g=_number(arm.g),
        timestep=_number(scenario.dt),
        integrator=_MJCF_INTEGRATORS[scenario.integrator],
    )


def write(scenario: Scenario, path: Path) -> Path:
    """Writes the generated model to `path` (atomically) and returns the path.

    Raises:
        ValidateError: when `path` holds a file this module did not write.
    """
    outputs.refuse_foreign_model(path)
    outputs.write_atomic(path, render(scenario))
    return path
