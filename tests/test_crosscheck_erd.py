"""example-robot-data by name: every URDF reachable by a unique name (`--erd list`), and
xacro and SRDF files refused as what they are."""

from __future__ import annotations

import struct
from pathlib import Path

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
    note = next(n for n in r.notes if "cannot decode or refuses were dropped" in n)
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


_TETRAHEDRON = ((0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1))
_FACES = ((0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3))


def _binary_stl(path: Path, faces) -> None:
    data = b"\0" * 80 + struct.pack("<I", len(faces))
    for face in faces:
        data += struct.pack("<3f", 0, 0, 0)
        data += b"".join(struct.pack("<3f", *_TETRAHEDRON[k]) for k in face) + b"\0\0"
    path.write_bytes(data)


def _ascii_stl(path: Path) -> None:
    facets = "".join(
        "facet normal 0 0 0\nouter loop\n"
        + "".join("vertex {} {} {}\n".format(*_TETRAHEDRON[k]) for k in face)
        + "endloop\nendfacet\n"
        for face in _FACES
    )
    path.write_text(f"solid t\n{facets}endsolid t\n")


def _urdf_with_mesh(path: Path, mesh: Path, inertia: str = 'ixx="0.01" iyy="0.01" izz="0.01"'):
    path.write_text(
        f'<robot name="m"><link name="base"/><link name="arm"><inertial><mass value="1"/>'
        f'<inertia {inertia} ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry>'
        f'<mesh filename="{mesh}"/></geometry></collision></link><joint name="j" '
        'type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>'
        "</joint></robot>"
    )
    return path


@pytest.mark.parametrize(
    ("kind", "reason"),
    [
        ("ascii", "arm: ascii.stl (an ASCII STL: MuJoCo reads binary STL only)"),
        ("flat", "arm: flat.stl (MuJoCo: at least 4 vertices required)"),
    ],
)
def test_a_mesh_mujocos_compiler_refuses_is_dropped_with_its_reason(tmp_path, kind, reason):
    """simple_humanoid's ASCII box.stl and alex_nub_hands' thin nub.obj stopped MuJoCo
    compiling them: the dynamics of links with an <inertial> do not need the mesh."""
    mesh = tmp_path / f"{kind}.stl"
    if kind == "ascii":
        _ascii_stl(mesh)
    else:  # two faces, three vertices: no volume
        _binary_stl(mesh, [(0, 1, 2), (0, 2, 1)])
    r = crosscheck.run(_urdf_with_mesh(tmp_path / "m.urdf", mesh), n=20)
    assert r.passed
    assert any(n.startswith("1 visual or collision meshes") and reason in n for n in r.notes)


def test_a_mesh_mujoco_takes_is_kept(tmp_path) -> None:
    mesh = tmp_path / "arm.stl"  # named as the link: an error about the link keeps it
    _binary_stl(mesh, _FACES)
    r = crosscheck.run(_urdf_with_mesh(tmp_path / "m.urdf", mesh), n=20)
    assert r.passed and not any("were dropped" in n for n in r.notes)
    bad = _urdf_with_mesh(tmp_path / "bad.urdf", mesh, 'ixx="0.001" iyy="0.001" izz="0.01"')
    with pytest.raises(ValidateError, match=r"link 'arm': principal moments .* violate A \+ B"):
        crosscheck.run(bad, n=5)
