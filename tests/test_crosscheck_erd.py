"""example-robot-data by name: every URDF reachable by a unique name (`--erd list`), and
xacro and SRDF files refused as what they are."""

from __future__ import annotations

import pytest

from validate import crosscheck
from validate.__main__ import main
from validate.crosscheck import erd
from validate.errors import ValidateError


def test_every_urdf_is_reachable_by_a_name() -> None:
    names = erd.models()
    every = set(erd.robots_dir().rglob("*.urdf"))
    assert set(names.values()) == every  # anymal_c's anymal.urdf too
    assert names["anymal"] != names["anymal_c_simple/anymal"]
    assert names["anymal_c_simple/anymal"].parts[-3] == "anymal_c_simple_description"


def test_erd_list_prints_the_names(capsys, tmp_path) -> None:
    assert main(["crosscheck", "--erd", "list", "--out", str(tmp_path / "o")]) == 0
    printed = capsys.readouterr().out.split()
    assert printed == sorted(erd.models()) and len(printed) == len(set(printed))
    assert "anymal_c_simple/anymal" in printed and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("name", "message"),
    [("robot.urdf.xacro", "is a xacro macro file"), ("robot.srdf", "is an SRDF")],
)
def test_xacro_and_srdf_are_refused_as_such(tmp_path, name, message) -> None:
    path = tmp_path / name
    path.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"/>')
    with pytest.raises(ValidateError, match=message):
        crosscheck.run(path, n=1)


def test_meshes_mujoco_cannot_decode_are_dropped_and_said(tmp_path) -> None:
    """A Collada mesh stopped MuJoCo compiling the URDF; links with <inertial> do not need it."""
    path = tmp_path / "dae.urdf"
    path.write_text(
        '<robot name="d"><link name="base"/><link name="arm"><inertial><origin xyz="0.1 0 0"/>'
        '<mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
        '</inertial><visual><geometry><mesh filename="meshes/arm.dae"/></geometry></visual>'
        '<collision><geometry><mesh filename="package://nowhere/arm.DAE"/></geometry>'
        '</collision></link><joint name="j" type="revolute"><parent link="base"/><child '
        'link="arm"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
        "</joint></robot>"
    )
    r = crosscheck.run(path, n=50)
    assert r.passed
    note = next(n for n in r.notes if "cannot decode were dropped" in n)
    assert note.startswith("2 visual or collision meshes") and "arm: arm.dae" in note


def test_package_paths_with_three_slashes_resolve() -> None:
    """talos_full_v2 writes package:///example-robot-data/..."""
    r = crosscheck.run(erd.find("talos_full_v2"), n=20)
    assert r.remaining.max <= r.bound


@pytest.mark.parametrize(
    ("inertia", "message"),
    [
        ('ixx="0.001" iyy="0.001" izz="0.01"', "violate A + B >= C by 0.008 kg*m^2"),
        ('ixx="0.001" iyy="0.001" izz="-0.001"', "the smallest not positive"),
    ],
    ids=["triangle", "negative"],
)
def test_an_impossible_inertia_names_the_link_and_condition(tmp_path, inertia, message) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(
        f'<robot name="b"><link name="base"/><link name="plate"><inertial><mass value="1"/>'
        f'<inertia {inertia} ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="j" '
        'type="continuous"><parent link="base"/><child link="plate"/><axis xyz="0 0 1"/>'
        "</joint></robot>"
    )
    with pytest.raises(ValidateError, match=r"link 'plate': principal moments") as caught:
        crosscheck.run(path, n=5)
    assert message in str(caught.value) and "\n" not in str(caught.value)
