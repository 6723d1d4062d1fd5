"""The cross-check: MuJoCo's mj_inverse vs Pinocchio's RNEA on any model, the gap's
attribution, joints matched by name, the closed form with link inertias, the `crosscheck`
command, and the input it refuses."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from validate import crosscheck
from validate.__main__ import main
from validate.arm import closed_form, link_inertia
from validate.arm.link_inertia import PlanarTwoLink
from validate.checks.check import CheckId, crosscheck_allowed_id
from validate.crosscheck import erd, refusals, sweep
from validate.engines import mujoco_model, pinocchio_model
from validate.errors import ValidateError

PENDULUM = erd.find("double_pendulum_simple")
# Both libraries' rigid-body torques on 1-dof chains: round-off of O(1) N*m torques.
ROUND_OFF = 1e-13  # [N*m]

# A branching URDF whose joints MuJoCo and Pinocchio order differently, with a
# continuous joint (Pinocchio: two coordinates cos q, sin q) and three axes.
BRANCH = """<robot name="branch">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="A"><inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="B"><inertial><origin xyz="0 0.1 0"/><mass value="0.7"/><inertia ixx="0.02" iyy="0.015" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="C"><inertial><origin xyz="0.1 0 0"/><mass value="0.3"/><inertia ixx="0.02" iyy="0.015" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="z_joint" type="continuous"><parent link="base"/><child link="B"/><origin xyz="0 0.2 0"/><axis xyz="0 0 1"/></joint>
  <joint name="a_joint" type="revolute"><parent link="base"/><child link="A"/><origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="m_joint" type="revolute"><parent link="A"/><child link="C"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""  # noqa: E501


@pytest.fixture(scope="module")
def pendulum() -> crosscheck.Crosscheck:
    return crosscheck.run(PENDULUM)


def test_double_pendulum_gap_is_contacts_and_damping(pendulum) -> None:
    """As loaded the engines differ by tens of N*m; contacts and damping explain all of it."""
    assert pendulum.plain.max > 10.0
    assert pendulum.explained_by == ("contacts", "damping")
    steps = {s.effect: s for s in pendulum.steps}
    # The URDF's boxes overlap: MuJoCo finds contacts at every state.
    assert (
        f"{pendulum.n_states} of {pendulum.n_states} states have contacts"
        in steps["contacts"].model_has
    )
    # Without contacts, what is left is damping b * qd: b = 0.05 N*m*s/rad, |qd| <= 5 rad/s.
    assert 0.24 < steps["contacts"].after.max <= 0.05 * crosscheck.QD_MAX
    assert steps["damping"].after.max <= ROUND_OFF
    assert pendulum.remaining.max <= ROUND_OFF and pendulum.passed
    assert pendulum.gravity_mujoco == pendulum.gravity_pinocchio == (0.0, 0.0, -9.81)


def test_double_pendulum_closed_form_with_link_inertias(pendulum, assert_close) -> None:
    arm = pendulum.closed_form.arm
    assert arm is not None
    # The URDF's numbers: l1 = 0.1 m; COMs 0.05 m and 0.1 m along the links; inertias
    # about the hinge (x) axis through each COM; gravity along -z, i.e. along -link 1.
    assert_close([arm.l1, arm.m1, arm.m2], [0.1, 0.2, 0.3], atol=1e-15, rtol=0, msg="l1, m")
    assert_close([*arm.a1, *arm.a2], [0.05, 0, 0.1, 0], atol=1e-15, rtol=0, msg="COMs")
    assert_close([arm.I1, arm.I2], [0.000177083, 0.001015625], atol=0, rtol=1e-12, msg="I")
    assert_close(arm.gravity, (-9.81, 0.0), atol=1e-15, rtol=0, msg="gravity in the plane")
    assert arm.damping == (0.05, 0.05)
    assert pendulum.closed_form.vs_rnea <= ROUND_OFF
    assert pendulum.closed_form.vs_mujoco <= ROUND_OFF


def test_cli_on_the_double_pendulum(tmp_path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "crosscheck", "--erd", "double_pendulum_simple",
         "--states", "300", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    last = [line for line in proc.stdout.splitlines() if line.startswith(("PASS", "FAIL"))][-1]
    assert "explained by: contacts, damping" in last
    doc = json.loads((tmp_path / "crosscheck-double_pendulum_simple.json").read_text())
    assert doc["passed"] is True and doc["explained_by"] == ["contacts", "damping"]
    assert {"plain", "steps", "remaining", "closed_form", "checks", "environment"} <= doc.keys()
    assert len(doc["environment"]["model_sha256"]) == 64
    assert doc["plain"]["p50"] <= doc["plain"]["p90"] <= doc["plain"]["p99"] <= doc["plain"]["max"]


def test_strict_fails_unless_the_effects_are_allowed(tmp_path, capsys) -> None:
    common = ["crosscheck", "--erd", "double_pendulum_simple", "--states", "100"]
    assert main([*common, "--strict", "--out", str(tmp_path / "a")]) == 1
    assert crosscheck_allowed_id("nothing") in capsys.readouterr().out.split("FAIL: ")[-1]
    allowed = ["--strict", "--allow", "contacts", "--allow", "damping"]
    assert main([*common, *allowed, "--out", str(tmp_path / "b")]) == 0


def test_joints_are_matched_by_name_not_position(tmp_path, assert_close) -> None:
    path = tmp_path / "branch.urdf"
    path.write_text(BRANCH)
    mj_model, _ = mujoco_model.load(path)
    pin_model = pin.buildModelFromUrdf(str(path))
    mj_names = [j.name for j in mujoco_model.joints(mj_model)]
    pin_names = list(pin_model.names)[1:]
    assert mj_names != pin_names and sorted(mj_names) == sorted(pin_names)  # orders differ
    result = crosscheck.run(path, n=200)
    assert result.plain.max <= ROUND_OFF and result.passed
    # Negative control: taking Pinocchio's joints in MuJoCo's positions is badly wrong.
    q, qd, qdd = crosscheck.sample_states([(-1, 1)] * 3, n=50, seed=1, qd_max=5, qdd_max=20)
    by_name = pinocchio_model.rnea_by_name(pin_model, mj_names, q, qd, qdd)
    by_position = pinocchio_model.rnea_by_name(pin_model, pin_names, q, qd, qdd)
    assert np.abs(by_name - by_position).max() > 1e-3
    assert_close(mujoco_model.inverse(mj_model, q, qd, qdd).tau, by_name, atol=ROUND_OFF,
                 rtol=0, msg="MuJoCo vs RNEA by name")  # fmt: skip


def test_libraries_reading_different_masses_fail_unexplained(tmp_path, capsys) -> None:
    """MuJoCo honours a URDF's <mujoco><compiler boundmass>; Pinocchio ignores it."""
    path = tmp_path / "bounded.urdf"
    path.write_text(BRANCH.replace('<robot name="branch">', '<robot name="branch"><mujoco>'
                                   '<compiler boundmass="0.6"/></mujoco>'))  # fmt: skip
    assert main(["crosscheck", str(path), "--states", "100", "--out", str(tmp_path)]) == 1
    printed = capsys.readouterr().out.splitlines()
    verdict = next(line for line in printed if line.startswith(("PASS", "FAIL")))
    assert verdict.startswith(f"FAIL: {CheckId.CROSSCHECK_RIGID_BODY}")
    assert "unexplained" in verdict and "explained by: no removed effect" in verdict
    assert "body 'C' (joint m_joint): mass 0.5 apart" in verdict


def test_mjcf_gravity_that_pinocchio_does_not_read_is_named(model_path) -> None:
    result = crosscheck.run(model_path, n=100)
    assert result.gravity_mujoco == (0.0, -9.8, 0.0)
    assert result.gravity_pinocchio == (0.0, 0.0, -9.81)
    assert result.explained_by == ("gravity",) and result.passed
    assert any("does not read <option gravity>" in note for note in result.notes)


def test_wrong_mass_in_the_closed_form_fails(pendulum) -> None:
    """A 1e-6 relative change of m2 moves the torques far past the bound."""
    arm = pendulum.closed_form.arm
    assert arm is not None
    q, qd, qdd = crosscheck.sample_states([(-math.pi, math.pi)] * 2, n=200, seed=0,
                                          qd_max=5, qdd_max=20)  # fmt: skip
    good = link_inertia.torques(q, qd, qdd, arm).rigid
    wrong = link_inertia.torques(
        q, qd, qdd, PlanarTwoLink(**{**arm.__dict__, "m2": arm.m2 * (1 + 1e-6)})
    )
    assert np.abs(good - wrong.rigid).max() > 10 * pendulum.bound


def test_closed_form_is_the_books_for_point_masses(book_arm, assert_close) -> None:
    book = book_arm
    # The book's arm as a link-inertia arm: each mass a point at its link's end.
    point = PlanarTwoLink(l1=book.l1, m1=book.m1, m2=book.m2, a1=(book.l1, 0.0),
                          a2=(book.l2, 0.0), I1=0.0, I2=0.0, gravity=(0.0, -book.g))  # fmt: skip
    rng = np.random.default_rng(3)
    theta, omega, alpha = (rng.uniform(-3, 3, (500, 2)) for _ in range(3))
    ours = link_inertia.torques(theta, omega, alpha, point)
    books = closed_form.torques(theta, omega, alpha, book)
    # The same terms regrouped: round-off of torques up to ~300 N*m.
    for part in link_inertia.RIGID_PARTS:
        assert_close(getattr(ours, part), getattr(books, part), atol=1e-12, rtol=0, msg=part)


# A planar arm off the book's axes: hinges along y, links with COMs off their centre
# lines, distributed inertia, an extra body on link 2, tilted gravity, and joint terms.
OFFSET = """<mujoco><option gravity="1.5 -2 -9"/><compiler angle="radian"/>
<worldbody><body name="l1" pos="0.1 0.2 0.3" euler="0 0 0">
  <joint name="j1" axis="0 1 0" damping="0.3" armature="0.02" stiffness="2" springref="0.4"/>
  <inertial pos="0.3 0.05 0.1" mass="1.3" diaginertia="0.02 0.03 0.015" quat="0.9 0.1 0.3 0.2"/>
  <body name="l2" pos="0.6 0.1 -0.2">
    <joint name="j2" axis="0 1 0" damping="0.1" armature="0.01"/>
    <inertial pos="0.2 -0.03 0.05" mass="0.8" diaginertia="0.01 0.012 0.008"/>
    <body name="tool" pos="0.4 0 0.1"><inertial pos="0 0 0" mass="0.25" diaginertia="0.001 0.001 0.001"/></body>
  </body>
</body></worldbody></mujoco>
"""  # noqa: E501


def test_closed_form_with_offsets_against_both_engines(tmp_path, assert_close) -> None:
    path = tmp_path / "offset.xml"
    path.write_text(OFFSET)
    result = crosscheck.run(path, n=300)
    arm = result.closed_form.arm
    assert arm is not None and arm.a1[1] != 0 and arm.a2[1] != 0  # off the centre lines
    assert result.closed_form.vs_rnea <= 1e-12 and result.closed_form.vs_mujoco <= 1e-12
    assert result.passed
    assert set(result.explained_by) == {"damping", "springs", "gravity"}
    model = mujoco.MjModel.from_xml_path(str(path))
    assert_close(arm.damping, model.dof_damping, atol=0, rtol=0, msg="damping read as is")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--erd", "double_pendulum_simpel"], "(did you mean 'double_pendulum_simple', "),
        (["--erd", "quadrotor"], "no URDF named 'quadrotor' (did you mean 'quadrotor_base'?)"),
        (["no/such/model.urdf"], "does not exist"),
        (["--erd", "double_pendulum_simple", "--states", "0"], "must be a positive integer"),
    ],
    ids=["unknown-erd", "erd-part-of-a-name", "missing", "zero-states"],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, message) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "crosscheck", *args, "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()
    # One line, short: at most three names, and how to list them all (not all 69).
    assert proc.stderr.count("\n") == 1 and len(proc.stderr) < 300, proc.stderr
    if "did you mean" in proc.stderr:
        assert "`python -m validate crosscheck --erd list` lists all" in proc.stderr


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<sdf/>", "root element <sdf>"),
        ("<mujoco><worldbody><body><joint name='f' type='ball'/><geom size='0.1'/></body>"
         "</worldbody></mujoco>", "joint .f. is a ball joint; .*replace it by slides and hinges"),
        ("<mujoco><worldbody><body name='p'><geom size='0.1'/></body>"
         "<body name='r'><joint name='b'/><geom size='0.1'/></body></worldbody></mujoco>",
         "first top-level body: .* 'p', which has no joint.*put the robot's body first"),
    ],
    ids=["not-a-model", "ball-joint", "jointless-first-top-level-body"],
)  # fmt: skip
def test_models_the_crosscheck_cannot_take_are_refused(tmp_path, text, message) -> None:
    path = tmp_path / "m.xml"
    path.write_text(text)
    with pytest.raises(ValidateError, match=message.replace("[", r"\[").replace("]", r"\]")):
        crosscheck.run(path, n=10)


def test_meshes_behind_package_paths_are_found() -> None:
    """double_pendulum.urdf names its STL meshes by package://example-robot-data/..."""
    result = crosscheck.run(erd.find("double_pendulum"), n=100)
    assert result.passed and "damping" in result.explained_by


def test_cli_writes_a_report_page_and_keeps_foreign_ones(tmp_path, capsys) -> None:
    common = ["crosscheck", "--erd", "double_pendulum_simple", "--states", "50"]
    assert main([*common, "--out", str(tmp_path)]) == 0
    page = tmp_path / "crosscheck-double_pendulum_simple.html"
    text = page.read_text("utf-8")
    assert 'content="validate report"' in text and "explained by: contacts, damping" in text
    assert "<svg" in text and "crosscheck-double_pendulum_simple.json" in text
    foreign = tmp_path / "f"
    foreign.mkdir()
    (foreign / "crosscheck-double_pendulum_simple.html").write_text("my page")
    assert main([*common, "--out", str(foreign)]) == 2
    assert "not a validate report" in capsys.readouterr().err
    assert (foreign / "crosscheck-double_pendulum_simple.html").read_text() == "my page"
    assert not (foreign / "crosscheck-double_pendulum_simple.json").exists()


_INERTIAL = (
    '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" '
    'iyz="0"/></inertial>'
)


def _hinge(name: str, parent: str, child: str) -> str:
    return (
        f'<joint name="{name}" type="continuous"><parent link="{parent}"/>'
        f'<child link="{child}"/><axis xyz="0 0 1"/></joint>'
    )


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("rigid.urdf", '<robot name="r"><link name="a"/></robot>',
         "has no joints: its 1 link is welded to the world (MuJoCo gives a URDF's root link"),
        ("stub.urdf", "<robot/>", "has no joints and no link (an empty <robot>, such as a xacro"),
        ("rigid.xml", "<mujoco><worldbody><body><geom size='0.1'/></body></worldbody></mujoco>",
         "has no joints: its 1 body is welded to the world, so there are no joint torques"),
        # A massless link between two hinges (as the hips of example-robot-data's human):
        # Pinocchio takes it, MuJoCo does not.
        ("virtual.urdf",
         f'<robot name="v"><link name="base"/><link name="virtual"/><link name="leg">'
         f'{_INERTIAL}</link>{_hinge("z", "base", "virtual")}{_hinge("x", "virtual", "leg")}'
         "</robot>",
         "does not compile in MuJoCo: mass and inertia of moving bodies must be larger than "
         "mjMINVAL (element 'virtual'): link 'virtual' (on joint 'z') has no <inertial>; give "
         "each moving link an <inertial> with a positive mass and inertia (Pinocchio accepts "
         'them), or let MuJoCo bound them with <mujoco><compiler boundmass="1e-6"'),
    ],
    ids=["one-link", "empty-urdf", "welded-mjcf", "massless-moving-link"],
)  # fmt: skip
def test_a_model_the_crosscheck_cannot_compare_is_refused_in_one_line(
    tmp_path, capsys, name, text, message
) -> None:
    path = tmp_path / name
    path.write_text(text)
    assert main(["crosscheck", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert "Element name" not in err  # MuJoCo's error, its element named in one line
    assert not any((tmp_path / "out").glob("*"))  # no results, no page


def test_a_massless_link_that_does_not_move_is_not_named(tmp_path) -> None:
    """MuJoCo fuses a link welded to its parent into it: only links a joint moves count."""
    path = tmp_path / "welded.urdf"
    path.write_text(
        f'<robot name="w"><link name="base"/><link name="leg">{_INERTIAL}</link>'
        '<link name="tip"/><joint name="weld" type="fixed"><parent link="leg"/>'
        f'<child link="tip"/></joint>{_hinge("z", "base", "leg")}</robot>'
    )
    assert refusals.massless_moving_links(path) == ()
    assert crosscheck.run(path, n=10).passed  # MuJoCo compiles it


def test_the_erd_refusals_say_what_is_wrong_and_what_to_do() -> None:
    """The sweep's reasons for example-robot-data's human (massless links between its
    hip and ankle axes) and ur3 (an empty <robot>)."""
    s = sweep.sweep(["human", "ur3"], n=10)
    human, ur3 = s.rows
    assert human.verdict == ur3.verdict == "REFUSED"
    assert (
        "mjMINVAL (element 'left_upperleg_virtual'): link 'left_upperleg_virtual' (on joint "
        "'left_hip_Z') has no <inertial>; the file also has: link 'left_upperleg_virtual_2' "
        "(on joint 'left_hip_X') has no <inertial> (and 17 more links); give each moving "
        "link an <inertial>" in human.reason
    )
    assert "has no joints and no link (an empty <robot>" in ur3.reason


def test_crosscheck_samples_a_continuous_hinge_over_one_turn(tmp_path, capsys) -> None:
    """URDF limits of +-1e308 overflowed the sampler; a hinge repeats every 2 pi."""
    urdf = tmp_path / "wheel.urdf"
    urdf.write_text(
        '<robot name="w"><link name="base"/><link name="wheel"><inertial><mass value="1"/>'
        '<origin xyz="0.1 0 0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" '
        'iyz="0"/></inertial></link><joint name="spin" type="revolute"><parent link="base"/>'
        '<child link="wheel"/><axis xyz="0 0 1"/><limit lower="-1e308" upper="1e308" '
        'effort="1" velocity="1"/></joint></robot>'
    )
    code = main(["crosscheck", str(urdf), "--out", str(tmp_path / "out"), "--no-report"])
    assert code == 0, capsys.readouterr().err  # the libraries agree to 2e-16 N*m on it


_PENDULUM = (
    '<mujoco><option gravity="{g}">{flag}</option><worldbody><body name="b">'
    '<joint name="j" type="hinge" axis="0 1 0"/>'
    '<geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.05" mass="1"/></body></worldbody>'
    "</mujoco>"
)


def test_gravity_switched_off_by_its_flag_is_no_gravity(tmp_path) -> None:
    """<flag gravity="disable"/> and gravity="0 0 0" are the same physics: the same verdict
    and numbers (MuJoCo's gravity is what it applies, not opt.gravity)."""
    found = {}
    for name, g, flag in [
        ("flag", "0 0 -9.81", '<flag gravity="disable"/>'),
        ("zero", "0 0 0", ""),
    ]:
        path = tmp_path / f"{name}.xml"
        path.write_text(_PENDULUM.format(g=g, flag=flag))
        found[name] = crosscheck.run(path, n=100)
    flag, zero = found["flag"], found["zero"]
    assert flag.gravity_mujoco == zero.gravity_mujoco == (0.0, 0.0, 0.0)
    assert flag.passed and zero.passed
    assert flag.remaining.max == zero.remaining.max and flag.plain.max == zero.plain.max
