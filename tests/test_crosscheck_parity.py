"""`crosscheck MODEL --against OTHER`: is this MJCF the same robot as that URDF?

A 3-link URDF with rotated inertial origins and a fixed tool link, converted by
MuJoCo's own compiler (`MjModel.from_xml_path`, then `mj_saveLastXML`): the faithful
conversion passes at the default tolerance (derived from the 6 significant digits
MuJoCo writes); faulty copies (one body's mass +1 %, a dropped inertia rotation, a
changed joint axis) fail naming that body and quantity; joints that do not match by
name, or trees that differ, are refused (exit 2)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import mujoco
import pytest

from validate import crosscheck
from validate.__main__ import main
from validate.checks import tolerances
from validate.checks.check import CheckId
from validate.errors import ValidateError

URDF = """<robot name="arm3">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0.02 0.01 0.15" rpy="0.3 -0.2 0.5"/><mass value="1.5"/><inertia ixx="0.02" iyy="0.018" izz="0.004" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.12 -0.01 0.02" rpy="-0.4 0.1 0.25"/><mass value="0.9"/><inertia ixx="0.003" iyy="0.011" izz="0.01" ixy="0" ixz="0.0004" iyz="0"/></inertial></link>
  <link name="wrist"><inertial><origin xyz="0.03 0.02 0" rpy="0.2 0.6 -0.3"/><mass value="0.4"/><inertia ixx="0.0008" iyy="0.0006" izz="0.0005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"><inertial><origin xyz="0.05 0 0.01" rpy="0 0.3 0"/><mass value="0.25"/><inertia ixx="0.0002" iyy="0.0003" izz="0.00025" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0 0.05 0.3" rpy="0 0.2 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="5"/></joint>
  <joint name="wrist_joint" type="revolute"><parent link="fore"/><child link="wrist"/><origin xyz="0.25 0 0" rpy="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="100" velocity="5"/></joint>
  <joint name="tool_mount" type="fixed"><parent link="wrist"/><child link="tool"/><origin xyz="0.08 0 0" rpy="0 0 0.4"/></joint>
</robot>
"""  # noqa: E501
N = 300


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> tuple[Path, Path]:
    """(the URDF, MuJoCo's conversion of it to MJCF)."""
    folder = tmp_path_factory.mktemp("parity")
    urdf, mjcf = folder / "arm3.urdf", folder / "arm3.xml"
    urdf.write_text(URDF)
    mujoco.mj_saveLastXML(str(mjcf), mujoco.MjModel.from_xml_path(str(urdf)))
    return urdf, mjcf


@pytest.fixture(scope="module")
def faithful(files) -> crosscheck.Crosscheck:
    urdf, mjcf = files
    return crosscheck.run(mjcf, against=urdf, n=N)


def _element(text: str, attribute: str) -> str:
    """The whole line of the converted MJCF holding `attribute`."""
    return next(line for line in text.splitlines() if attribute in line)


def test_a_faithful_conversion_passes_at_the_default_tolerance(faithful, files) -> None:
    urdf, mjcf = files
    assert faithful.against == str(urdf) and faithful.model_path == str(mjcf)
    assert faithful.rtol == tolerances.CROSSCHECK_RTOL_WRITTEN == 2e-5
    # The two files differ in the 6th digit (not round-off), and that is accepted.
    assert 1e-12 < faithful.remaining.max <= faithful.bound
    assert faithful.passed and faithful.differences == ()
    assert faithful.explained_by == ()
    rigid = next(c for c in faithful.checks if c.name == CheckId.CROSSCHECK_RIGID_BODY)
    assert "6 significant digits" in rigid.reason


def test_rtol_tightens_the_bound_at_its_edge(faithful, files) -> None:
    """Just above the faithful conversion's gap passes; just below fails."""
    urdf, mjcf = files
    gap, scale = faithful.remaining.max, faithful.torque_scale
    inside = crosscheck.run(mjcf, against=urdf, n=N, atol=0.0, rtol=1.01 * gap / scale)
    outside = crosscheck.run(mjcf, against=urdf, n=N, atol=0.0, rtol=0.99 * gap / scale)
    assert inside.passed and not outside.passed


def _faulty(text: str, fault: str) -> str:
    if fault == "mass":  # the forearm's mass 1 % heavier
        return text.replace('mass="0.9"', 'mass="0.909"')
    if fault == "rotation":  # the wrist's inertial frame's rotation dropped
        line = _element(text, 'mass="0.65"')
        return text.replace(line, re.sub(r' quat="[^"]*"', "", line))
    line = _element(text, 'name="elbow"')  # the elbow's axis tilted by 0.1 rad
    return text.replace(line, line.replace('axis="0 1 0"', 'axis="0 0.995 0.0998"'))


@pytest.mark.parametrize(
    ("fault", "body", "quantity"),
    [
        ("mass", "fore", "mass"),
        ("rotation", "wrist", "rotational inertia"),
        ("axis", "fore", "joint axis"),
    ],
)
def test_a_faulty_copy_fails_naming_the_body(files, tmp_path, fault, body, quantity) -> None:
    urdf, mjcf = files
    wrong = tmp_path / f"{fault}.xml"
    text = _faulty(mjcf.read_text(), fault)
    assert text != mjcf.read_text()
    wrong.write_text(text)
    r = crosscheck.run(wrong, against=urdf, n=N)
    assert not r.passed and r.remaining.max > r.bound
    first = r.differences[0]
    assert (first.body, first.quantity) == (body, quantity)
    assert f"body {body!r}" in r.verdict() and quantity in r.verdict()
    if fault == "rotation":
        assert "inertial rotation dropped" in first.cause
    if fault == "mass":
        assert first.mujoco == pytest.approx(0.909) and first.pinocchio == pytest.approx(0.9)
        assert [d.quantity for d in r.differences] == ["mass"]  # nothing else differs


def test_cli_parity_writes_json_and_page(files, tmp_path, capsys) -> None:
    urdf, mjcf = files
    args = ["crosscheck", str(mjcf), "--against", str(urdf), "--states", "100"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"Pinocchio loads {urdf} (URDF" in out
    doc = json.loads((tmp_path / "crosscheck-arm3.json").read_text())
    assert doc["against"] == str(urdf) and doc["passed"] is True
    assert len(doc["against_sha256"]) == 64 and doc["differences"] == []
    page = (tmp_path / "crosscheck-arm3.html").read_text()
    assert "in Pinocchio" in page and 'id="bodies"' in page
    # Tightened, the 6th-digit differences fail (exit 1).
    assert main([*args, "--rtol", "1e-9", "--out", str(tmp_path / "t")]) == 1


def test_joints_that_do_not_match_by_name_are_refused(files, tmp_path, capsys) -> None:
    urdf, mjcf = files
    renamed = tmp_path / "renamed.xml"
    renamed.write_text(mjcf.read_text().replace('name="elbow"', 'name="elbow2"'))
    out = tmp_path / "o"
    assert main(["crosscheck", str(renamed), "--against", str(urdf), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "only in MuJoCo ['elbow2'], only in Pinocchio ['elbow']" in err
    assert err.count("\n") == 1 and not (out.exists() and any(out.iterdir()))


def test_trees_that_differ_are_refused(tmp_path) -> None:
    """Same joint names, but b rides on a in the URDF and on the base in the MJCF."""
    link = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'  # noqa: E501
    urdf = tmp_path / "chain.urdf"
    urdf.write_text(
        f'<robot name="c"><link name="base"/><link name="A">{link}</link><link name="B">'
        f'{link}</link><joint name="a" type="continuous"><parent link="base"/><child '
        'link="A"/><axis xyz="0 0 1"/></joint><joint name="b" type="continuous"><parent '
        'link="A"/><child link="B"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/></joint></robot>'
    )
    mjcf = tmp_path / "split.xml"
    mjcf.write_text(
        "<mujoco><worldbody><body name='A'><joint name='a' axis='0 0 1'/><inertial "
        "pos='0 0 0' mass='1' diaginertia='0.01 0.01 0.01'/></body><body name='B' "
        "pos='0.2 0 0'><joint name='b' axis='0 0 1'/><inertial pos='0 0 0' mass='1' "
        "diaginertia='0.01 0.01 0.01'/></body></worldbody></mujoco>"
    )
    with pytest.raises(ValidateError, match="b rides on the base in MuJoCo, on a in Pinocchio"):
        crosscheck.run(mjcf, against=urdf, n=10)


def test_users_assertion_takes_a_second_file(files, tmp_path) -> None:
    from validate.testing import assert_inverse_dynamics_agree

    urdf, mjcf = files
    assert assert_inverse_dynamics_agree(mjcf, against=urdf, states=100).passed
    wrong = tmp_path / "heavy.xml"
    wrong.write_text(_faulty(mjcf.read_text(), "mass"))
    with pytest.raises(AssertionError, match="body 'fore' \\(joint elbow\\): mass"):
        assert_inverse_dynamics_agree(wrong, against=urdf, states=100)
