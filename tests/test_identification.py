"""The book's arm is identified in a model by its physics, never by how the file is written.

m1 is the mass on joint 2's axis and m2 the mass at the end-effector site, whichever
bodies carry them; controls reach each joint through the actuator that drives it; the
point-mass limit and the generated pseudo-inertias scale with m l^2. Look-alikes (the
same arm written otherwise) must get the shipped model's verdict on every check; a mass
off its point must FAIL, naming its body and offset.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate.arm import closed_form
from validate.arm.params import Arm
from validate.checks import audit, tolerances
from validate.checks.check import Check, CheckId
from validate.checks.torques import parts_scale
from validate.engines import mujoco_arm, mujoco_effects, mujoco_model, mujoco_sim
from validate.errors import ValidateError
from validate.task import modelgen, scenario

MUTANTS = tomllib.loads((Path(__file__).parent / "mutants" / "mutants.toml").read_text("utf-8"))
LOOKALIKES = {spec["name"]: spec for spec in MUTANTS["lookalike"]}

M1_INERTIAL = '<inertial pos="1.0 0 0" mass="2.268" diaginertia="1e-12 1e-12 1e-12"/>'
M2_INERTIAL = '<inertial pos="1.0 0 0" mass="4.535" diaginertia="1e-12 1e-12 1e-12"/>'


def _replacements(name: str) -> tuple[tuple[str, str], ...]:
    return tuple((old, new) for old, new in LOOKALIKES[name]["replace"])


def _assumptions(model: mujoco.MjModel) -> Check:
    """The assumptions check of `model`, its effects taken at the identification
    configurations with rates and accelerations of order one (seeded)."""
    f = mujoco_arm.facts(model)
    theta = np.array(audit.IDENTIFICATION_THETA)
    rng = np.random.default_rng(3)
    omega, alpha = rng.uniform(-1, 1, theta.shape), rng.uniform(-1, 1, theta.shape)
    parts = closed_form.torques(theta, omega, alpha, f.arm)
    gap = mujoco_effects.forward(model, theta, omega, parts.total).actuator_gap
    effects = audit.task_effects(model, (theta, omega, alpha), gap, parts_scale(parts))
    return audit.audit_assumptions(f, effects)


def _facts(path: Path) -> mujoco_arm.ArmFacts:
    return mujoco_arm.facts(mujoco_arm.load(path))


@pytest.mark.parametrize("name", list(LOOKALIKES))
def test_lookalike_gets_the_shipped_models_verdict_on_every_check(
    name, mutant_cli, example3a_results
) -> None:
    run = mutant_cli(*_replacements(name))
    got = {c["name"]: c["passed"] for c in run.doc()["checks"]}
    shipped = {c.name: c.passed for c in example3a_results.checks}
    assert got == shipped, f"{name}: {[k for k in got if got[k] != shipped.get(k)]}"


@pytest.mark.parametrize(
    "name",
    [
        "m1 as a welded child body",
        "m1 split between two bodies at joint 2",
        "part of m1 carried by link 2 at joint 2",
        "tip mass on a welded child body",
        "a welded body between the joints",
        "masses and site displaced along the hinge axes",
        "a mass on joint 1's axis",
        "renamed, regrouped, motors reordered",
    ],
)
def test_lookalike_is_identified_as_the_book_arm(name, mutant, book_arm, assert_close) -> None:
    f = _facts(mutant(*_replacements(name)))
    # Sums of the same decimal masses and norms of offsets: a few ulp at most.
    for key in ("l1", "l2", "m1", "m2", "g"):
        assert_close(getattr(f.arm, key), getattr(book_arm, key), atol=0, rtol=1e-15, msg=key)
    assert audit.stray_masses(f) == [] and audit.spread_masses(f) == []


def test_split_masses_add_up_whichever_link_carries_them(mutant) -> None:
    f = _facts(mutant(*_replacements("part of m1 carried by link 2 at joint 2")))
    at_joint2 = sorted((b.body, b.joint, b.mass) for b in f.masses if b.at == "joint 2")
    assert at_joint2 == [("elbow_mass", 2, 1.268), ("link1", 1, 1.0)]
    assert [(b.body, b.at) for b in f.masses if b.at == "end effector"] == [
        ("link2", "end effector")
    ]


def test_controls_go_to_the_actuator_of_each_joint(mutant, model_path) -> None:
    swapped = mujoco_arm.load(mutant(*_replacements("motors listed in the other order")))
    shipped = mujoco_arm.load(model_path)
    assert list(swapped.actuator_trnid[:, 0]) == [1, 0]
    tau = np.array([[10.0, -3.0], [7.5, 2.0]])  # (tau1, tau2) per row [N*m]
    assert np.array_equal(mujoco_arm.controls(swapped, tau), tau[:, ::-1])
    assert np.array_equal(mujoco_arm.controls(shipped, tau), tau)
    # The same torques through either file: the same motion, to the bit.
    q0, qd0 = np.array([0.3, 1.1]), np.zeros(2)
    runs = [
        mujoco_sim.simulate(m, q0, qd0, mujoco_arm.controls(m, np.tile(tau[0], (50, 1))),
                            dt=1e-3, integrator="rk4")
        for m in (shipped, swapped)
    ]  # fmt: skip
    assert np.array_equal(runs[0].qpos, runs[1].qpos)
    assert np.abs(runs[0].qpos[-1] - q0).max() > 1e-3  # the torques did move the arm


def test_a_mass_1_cm_off_joint_2_fails_naming_body_and_offset(mutant) -> None:
    path = mutant(('<inertial pos="1.0 0 0" mass="2.268"', '<inertial pos="0.99 0 0" mass="2.268"'))
    check = _assumptions(mujoco_arm.load(path))
    assert not check.passed and check.value == 1
    assert "body 'link1' (link 1) holds 2.268 kg 0.01 m from joint 2" in check.detail


def test_a_mass_on_link_2_off_its_points_fails_naming_its_body(mutant) -> None:
    extra = (
        '<body name="lump" pos="0.4 0.1 0">'
        '<inertial pos="0 0 0" mass="0.5" diaginertia="1e-13 1e-13 1e-13"/></body>'
    )
    f = _facts(mutant(('<joint name="joint2"/>', '<joint name="joint2"/>' + extra)))
    stray = audit.stray_masses(f)
    assert len(stray) == 1 and "body 'lump' (link 2) holds 0.5 kg" in stray[0]
    assert f"{np.hypot(0.4, 0.1):.3g} m from joint 2" in stray[0]


@pytest.mark.parametrize(("share", "passes"), [(0.5, True), (2.0, False)])
def test_mass_position_edge(mutant, share, passes) -> None:
    """Just inside POSITION_RTOL of the reach passes, just outside fails."""
    offset = share * tolerances.POSITION_RTOL * 2.0  # reach l1 + l2 = 2 m
    f = _facts(
        mutant((M1_INERTIAL, M1_INERTIAL.replace('pos="1.0 0 0"', f'pos="{1.0 - offset!r} 0 0"')))
    )
    assert (audit.stray_masses(f) == []) is passes


@pytest.mark.parametrize(("share", "passes"), [(0.9, True), (1.1, False)])
def test_point_mass_inertia_edge(mutant, share, passes) -> None:
    """I <= PSEUDO_INERTIA_MAX (m1 + m2) l^2 is a point mass; 10 % more is not."""
    inertia = share * tolerances.PSEUDO_INERTIA_MAX * (2.268 + 4.535) * 1.0**2
    text = f'diaginertia="{inertia!r} {inertia!r} {inertia!r}"'
    f = _facts(mutant((M2_INERTIAL, M2_INERTIAL.replace('diaginertia="1e-12 1e-12 1e-12"', text))))
    spread = audit.spread_masses(f)
    assert (spread == []) is passes
    if not passes:
        assert spread[0].startswith("body 'link2' has inertia") and "(m1 + m2) l^2" in spread[0]


def _rotor(mass: str, inertia: str) -> tuple[str, str]:
    body = (
        f'<body name="rotor"><inertial pos="0.3 0.2 0" mass="{mass}" '
        f'diaginertia="{inertia} {inertia} {inertia}"/></body>'
    )
    return ('<joint name="joint2"/>', '<joint name="joint2"/>' + body)


def test_a_massless_body_with_inertia_is_no_point_mass(mutant) -> None:
    f = _facts(mutant(_rotor("0", "1e-9")))
    assert audit.spread_masses(f) == [
        "body 'rotor' has inertia 1e-09 kg*m^2 (1.47e-10 (m1 + m2) l^2)"
    ]


def test_a_near_massless_body_is_judged_against_the_arm(mutant) -> None:
    """1e-14 kg with 1e-12 kg*m^2, 0.36 m from any point of the arm: 1e-12 of the arm's
    (m1 + m2) l^2, which it cannot move; judged against its own mass it would be a rotor."""
    f = _facts(mutant(_rotor("1e-14", "1e-12")))
    assert audit.spread_masses(f) == [] and audit.stray_masses(f) == []
    heavier = _facts(mutant(_rotor("1e-6", "1e-12")))
    assert [s.split(" holds ")[0] for s in audit.stray_masses(heavier)] == ["body 'rotor' (link 2)"]


def _terms_at_identification_states(arm: Arm) -> closed_form.DynamicsTerms:
    theta = np.array(audit.IDENTIFICATION_THETA)
    return closed_form.terms(theta, np.zeros_like(theta), arm)


@pytest.mark.parametrize("term", ["mass", "gravity"])
@pytest.mark.parametrize(("share", "passes"), [(0.9, True), (1.1, False)])
def test_identification_tolerance_edge(book_arm, term, share, passes) -> None:
    """A gap of 0.9 of the bound relative to the largest entry passes; 1.1 fails."""
    book = _terms_at_identification_states(book_arm)
    values = getattr(book, term).copy()
    values.flat[3] += share * tolerances.IDENTIFICATION.value * np.abs(values).max()
    engine = closed_form.DynamicsTerms(**{**book.__dict__, term: values})
    check = audit.audit_identification(book, engine)
    assert check.name == CheckId.IDENTIFICATION and check.passed is passes
    assert check.reason == tolerances.IDENTIFICATION.reason


def test_identification_names_the_entry_and_state(mutant) -> None:
    """A 1 cm offset of m1 along link 1 changes M11 most, at the straight arm."""
    model = mujoco_arm.load(
        mutant(('<inertial pos="1.0 0 0" mass="2.268"', '<inertial pos="0.99 0 0" mass="2.268"'))
    )
    f = mujoco_arm.facts(model)
    theta = np.array(audit.IDENTIFICATION_THETA)
    engine, _ = mujoco_model.dynamics_terms(model, theta, np.zeros_like(theta))
    check = audit.audit_identification(_terms_at_identification_states(f.arm), engine)
    assert not check.passed and check.value > 1e-3
    assert "M11 (mass matrix)" in check.detail and "theta = (0, 0)" in check.detail


def test_both_hinges_on_one_body_are_refused(tmp_path) -> None:
    text = scenario.default_model_path().read_text("utf-8").replace('<joint name="joint2"/>', "")
    text = text.replace('<joint name="joint1"/>', '<joint name="joint1"/><joint name="joint2"/>')
    path = tmp_path / "one_body.xml"
    path.write_text(text, "utf-8")
    with pytest.raises(ValidateError, match="joint 2 does not ride on joint 1"):
        mujoco_arm.load(path)


def test_compiled_joints_follow_the_tree_whatever_the_file_order() -> None:
    """A URDF may list its joints child first; MuJoCo numbers them parents first, so
    compiled joint 0 is always joint 1, the hinge nearer the base."""
    inertial = ('<inertial><origin xyz="1 0 0"/><mass value="1"/><inertia ixx="1e-12" '
                'iyy="1e-12" izz="1e-12" ixy="0" ixz="0" iyz="0"/></inertial>')  # fmt: skip
    urdf = f"""<robot name="arm"><link name="base"/>
      <link name="upper">{inertial}</link><link name="fore">{inertial}</link>
      <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/>
        <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
      <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/>
        <axis xyz="0 0 1"/></joint></robot>"""
    model = mujoco.MjModel.from_xml_string(urdf)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(2)]
    assert names == ["shoulder", "elbow"]
    assert model.body_parentid[model.jnt_bodyid[1]] == model.jnt_bodyid[0]


def _scaled(example3a: scenario.Scenario, *, mass: float, length: float) -> scenario.Scenario:
    a = example3a.arm
    arm = Arm(l1=a.l1 * length, l2=a.l2 * length, m1=a.m1 * mass, m2=a.m2 * mass, g=a.g)
    return type(example3a)(**{**example3a.__dict__, "arm": arm})


@pytest.mark.parametrize(
    ("mass", "length"), [(1e-3 / 2.268, 1.0), (1.0, 1.0), (1e3, 1.0), (1.0, 1e-2), (1.0, 1e2)]
)
def test_generated_model_passes_the_audit_at_every_scale(tmp_path, example3a, mass, length):
    """Pseudo-inertias of 1e-12 m l^2 (rounded down to a power of ten) are point masses
    to the audit, which judges them relative to m l^2: the same verdict at every scale."""
    sc = _scaled(example3a, mass=mass, length=length)
    model = mujoco_arm.load(modelgen.write(sc, tmp_path / "arm.xml"))
    f = mujoco_arm.facts(model)
    assumptions = _assumptions(model)
    assert assumptions.passed, assumptions.detail
    theta = np.array(audit.IDENTIFICATION_THETA)
    engine, _ = mujoco_model.dynamics_terms(model, theta, np.zeros_like(theta))
    check = audit.audit_identification(_terms_at_identification_states(f.arm), engine)
    assert check.passed, check.detail


@pytest.mark.parametrize(("mass", "length"), [(1e-3, 1.0), (2.268, 1.0), (1e5, 30.0)])
def test_generated_pseudo_inertia_is_a_decade_under_the_point_mass_limit(mass, length) -> None:
    inertia = modelgen.pseudo_inertia(mass, length)
    m_l2 = mass * length**2
    assert 1e-13 * m_l2 < inertia <= modelgen.PSEUDO_INERTIA_RATIO * m_l2
    assert modelgen.PSEUDO_INERTIA_RATIO * 10 <= tolerances.PSEUDO_INERTIA_MAX


def test_mujocos_smallest_inertia_is_the_generators_floor(tmp_path, example3a) -> None:
    """MuJoCo rejects a moving body with inertia below mjMINVAL, so an arm with m l^2 of
    1e-6 kg*m^2 gets 1e-15 kg*m^2 = 1e-9 m l^2: it compiles, and the audit says the masses
    are no longer points rather than the run passing on a model that is not the book's."""
    assert mujoco.mjMINVAL == modelgen.MJMINVAL
    assert modelgen.pseudo_inertia(1e-4, 0.1) == modelgen.MJMINVAL
    sc = _scaled(example3a, mass=1e-4 / 2.268, length=0.1)
    f = _facts(modelgen.write(sc, tmp_path / "tiny.xml"))
    assert len(audit.spread_masses(f)) == 2


def test_fixed_1e12_pseudo_inertia_on_a_1_g_arm_is_no_point_mass(tmp_path, example3a) -> None:
    """The old template's absolute 1e-12 kg*m^2 is 1e-9 m l^2 on a 1 g arm: it fails,
    naming both bodies."""
    sc = _scaled(example3a, mass=1e-3 / 2.268, length=1.0)
    text = modelgen.render(sc)
    inertia = repr(modelgen.pseudo_inertia(sc.arm.m1, 1.0))
    path = tmp_path / "fixed.xml"
    path.write_text(text.replace(f'diaginertia="{inertia} {inertia} {inertia}"',
                                 'diaginertia="1e-12 1e-12 1e-12"'), "utf-8")  # fmt: skip
    spread = audit.spread_masses(_facts(path))
    assert [s.split(" has ")[0] for s in spread] == ["body 'link1'", "body 'link2'"]


def test_the_1_g_arm_passes_through_the_cli(tmp_path) -> None:
    """A scenario TOML with m1 = m2 = 0.001 kg, run by `python -m validate run FILE` on its
    generated model: every check passes (with the fixed 1e-12 kg*m^2 pseudo-inertias the
    point-mass energy and two order checks failed)."""
    source = resources.files("validate.task") / "scenarios" / "example3a.toml"
    lines = []
    for line in source.read_text("utf-8").splitlines():
        if line.startswith(("m1 =", "m2 =")):
            line = f"{line[:2]} = 0.001"
        elif line.startswith("name ="):
            line = 'name = "one-gram"'
        lines.append(line)
    assert lines.count("m1 = 0.001") == lines.count("m2 = 0.001") == 1
    toml = tmp_path / "one-gram.toml"
    toml.write_text("\n".join(lines) + "\n", "utf-8")
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "run", str(toml), "--out", str(out), "--no-report"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "PASS: all" in proc.stdout
    model = mujoco_arm.load(out / "one-gram.xml")
    assert model.body_mass[1] == model.body_mass[2] == 0.001
    assert np.array_equal(model.body_inertia[1:], np.full((2, 3), 1e-15))


def test_the_results_say_which_bodies_carry_m1_and_m2(example3a_cli, book_arm) -> None:
    """The JSON names each body with the point it counts for; the text says it in one line."""
    found = example3a_cli.doc()["identified_arm"]
    assert found["arm"] == {key: getattr(book_arm, key) for key in ("l1", "l2", "m1", "m2", "g")}
    assert [
        (b["body"], b["joint"], b["at"], b["counts_as"], b["mass"]) for b in found["masses"]
    ] == [("link1", 1, "joint 2", "m1", 2.268), ("link2", 2, "end effector", "m2", 4.535)]
    assert (
        "m1 = 2.268 kg at joint 2 (body 'link1' on link 1); m2 = 4.535 kg at the end "
        "effector (body 'link2' on link 2)" in example3a_cli.out
    )


@pytest.mark.parametrize(
    ("name", "m1_bodies", "text"),
    [
        ("m1 split between two bodies at joint 2", [("link1", 1, 1.0), ("m1_rest", 1, 1.268)],
         "m1 = 2.268 kg at joint 2 ('link1' 1 kg on link 1 + 'm1_rest' 1.268 kg on link 1)"),
        ("part of m1 carried by link 2 at joint 2",
         [("link1", 1, 1.0), ("elbow_mass", 2, 1.268)],
         "m1 = 2.268 kg at joint 2 ('link1' 1 kg on link 1 + 'elbow_mass' 1.268 kg on link 2)"),
        ("a mass on joint 1's axis", [("link1", 1, 2.268)],
         "; on joint 1's axis (never moves): 'hub' 1 kg"),
    ],
)  # fmt: skip
def test_split_and_welded_masses_are_shown_body_by_body(name, m1_bodies, text, mutant_cli) -> None:
    run = mutant_cli(*_replacements(name))
    masses = run.doc()["identified_arm"]["masses"]
    m1 = [(b["body"], b["joint"], b["mass"]) for b in masses if b["counts_as"] == "m1"]
    assert m1 == m1_bodies and text in run.out
    assert sum(b["mass"] for b in masses if b["counts_as"] == "m2") == 4.535


def test_a_mass_off_its_point_is_shown_where_it_was_counted(mutant_cli) -> None:
    """m1 1 cm short of joint 2 still counts as m1 (the assumptions check fails on it);
    the JSON gives its offset, so the failing run shows which body is off and by how much."""
    run = mutant_cli(
        ('<inertial pos="1.0 0 0" mass="2.268"', '<inertial pos="0.99 0 0" mass="2.268"')
    )
    assert run.code == 1
    link1 = run.doc()["identified_arm"]["masses"][0]
    assert (link1["body"], link1["counts_as"]) == ("link1", "m1")
    assert abs(link1["offset"] - 0.01) < 1e-12
