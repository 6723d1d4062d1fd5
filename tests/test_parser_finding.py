"""Models Pinocchio's MJCF parser misreads or refuses pass, and the run names the parser's
reading as a finding (results' `warnings`), never as a failure.

Each variant is a [[lookalike]] of tests/mutants/mutants.toml (test_mutants.py asserts it
PASSes through `python -m validate example3a --model VARIANT`; the same run is looked at
here): first shown to be the book's arm by MuJoCo's own dynamics, then its finding read.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate.crosscheck import parser_finding
from validate.engines import mujoco_arm, pinocchio_model

LOOKALIKES = {
    spec["name"]: tuple((old, new) for old, new in spec["replace"])
    for spec in tomllib.loads(
        (Path(__file__).parent / "mutants" / "mutants.toml").read_text("utf-8")
    )["lookalike"]
}
# What each finding must say: Pinocchio's reading, and its cause where one is known.
MISREAD = {
    "point masses on visual geoms": (
        "body 'link1' (joint joint1): mass MuJoCo 2.268, Pinocchio 0",
        "body 'link2' (joint joint2): mass MuJoCo 4.535, Pinocchio 0",
        "Pinocchio's MJCF parser ignores the mass of geoms with contype = conaffinity = 0",
    ),
    "point masses on shell-inertia geoms": (
        "Pinocchio's own MJCF parser refuses model file",
        "Shell inertia computation is not supported yet",
    ),
    "the end-effector site on a body of its own": (
        "Pinocchio's own MJCF parser refuses model file",
        "Cannot get inertia from geom and no inertia was found",
    ),
    "link 2 hung from nested massless bodies": (
        "Pinocchio's own MJCF parser refuses model file",
        "Cannot get inertia from geom and no inertia was found",
    ),
    "a static body in the world": (
        "Pinocchio's own MJCF parser refuses model file",
        "Cannot get inertia from geom and no inertia was found",
    ),
    "link 2 placed by a <frame>": (
        "with joints (joint1), MuJoCo compiles (joint1, joint2)",
        "the file has a <frame>, whose bodies Pinocchio's MJCF parser skips",
    ),
}
EPS = float(np.finfo(float).eps)
# MuJoCo's dynamics of a variant against the shipped model's: the same arm compiled from
# other text. The compiler writes the same numbers, or (a density for a mass, a placement
# composed through a frame or bodies) numbers a few ulp off: 2.2680000000000002 kg for
# 2.268. qacc, M and qfrc_bias carry that through one forward pass: 64 eps of each
# quantity's scale holds it; a 1e-9 relative change of a mass or length is 4.5e6 eps.
ROUNDOFF_EPS = 64


def _dynamics(model: mujoco.MjModel, q, qd, ctrl) -> np.ndarray:
    data = mujoco.MjData(model)
    rows = []
    for k in range(len(q)):
        data.qpos[:], data.qvel[:], data.ctrl[:] = q[k], qd[k], ctrl[k]
        mujoco.mj_forward(model, data)
        mass = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass)
        rows.append(np.r_[data.qacc, mass.ravel(), data.qfrc_bias])
    return np.array(rows)


@pytest.mark.parametrize("name", list(MISREAD))
def test_variant_is_the_book_arm_by_mujocos_dynamics(name, mutant, model_path) -> None:
    shipped = mujoco_arm.load(model_path)
    variant = mujoco_arm.load(mutant(*LOOKALIKES[name]))
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-np.pi, np.pi, (200, 2)), rng.uniform(-5.0, 5.0, (200, 2))
    ctrl = rng.uniform(-150.0, 150.0, (200, 2))
    a, b = _dynamics(shipped, q, qd, ctrl), _dynamics(variant, q, qd, ctrl)
    # Per quantity (qacc, M, qfrc_bias), against its own scale.
    for cols in (slice(0, 2), slice(2, 6), slice(6, 8)):
        scale = float(np.abs(a[:, cols]).max())
        gap = float(np.abs(a[:, cols] - b[:, cols]).max())
        assert gap <= ROUNDOFF_EPS * EPS * scale, f"{name}: {gap:.3g} of {scale:.3g}"


@pytest.mark.parametrize("name", list(MISREAD))
def test_variant_passes_and_the_finding_names_pinocchios_reading(name, mutant_cli) -> None:
    run = mutant_cli(*LOOKALIKES[name])
    assert run.code == 0, run.out[-2000:]
    found = [w for w in run.doc()["warnings"] if "Pinocchio's own MJCF parser" in w]
    assert len(found) == 1, run.doc()["warnings"]
    for part in MISREAD[name]:
        assert part in found[0], f"{name}: {part!r} not in {found[0]!r}"
    assert found[0].endswith(parser_finding.NOT_USED)
    assert f"warning: {found[0]}" in run.out  # on the terminal too


def test_the_shipped_model_has_no_parser_finding(example3a_cli) -> None:
    assert example3a_cli.code == 0
    assert example3a_cli.doc()["warnings"] == []


def test_a_static_body_listed_first_is_named_as_the_cause(mutant) -> None:
    """Pinocchio's parser reads only the world's first body: with a static pedestal first
    (given an inertial, so that it parses) it finds no joint."""
    path = mutant(
        (
            "<worldbody>\n",
            '<worldbody>\n    <body name="pedestal"><inertial pos="0 0 0" mass="20" '
            'diaginertia="1 1 1"/></body>\n',
        )
    )
    model = mujoco_arm.load(path)
    compiled = pinocchio_model.from_mujoco(model)
    q = np.zeros((1, 2))
    tau = pinocchio_model.rnea(compiled, q, q, q)
    text = parser_finding.finding(model, compiled, path, (q, q, q), tau)
    assert text is not None
    assert "with joints (none), MuJoCo compiles (joint1, joint2)" in text
    assert "the world has 2 bodies (pedestal, link1)" in text
