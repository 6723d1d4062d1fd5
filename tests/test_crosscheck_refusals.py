"""Refusals in the user's terms (issue 19 item 5): MuJoCo's own error first with the element
and line it names, then the file's other defects, then the fix; round-off is no defect;
whitespace before <?xml is read; package:// names --package-dir."""

from __future__ import annotations

from pathlib import Path

import pytest

from validate import crosscheck
from validate.crosscheck import refusals
from validate.errors import ValidateError

_BASE = '<link name="base"/>'


def _link(name: str, ixx: str = "0.01", iyy: str = "0.01", izz: str = "0.01") -> str:
    return (
        f'<link name="{name}"><inertial><mass value="1"/><inertia ixx="{ixx}" iyy="{iyy}" '
        f'izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )


def _joint(name: str, child: str, limit: str = 'effort="1" velocity="1"') -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="base"/><child link="{child}"/>'
        f'<axis xyz="0 0 1"/><limit lower="-1" upper="1" {limit}/></joint>'
    )


def _write(tmp_path: Path, body: str, *, before: str = "") -> Path:
    path = tmp_path / "r.urdf"
    path.write_text(f'{before}<?xml version="1.0"?>\n<robot name="r">\n{body}\n</robot>\n')
    return path


def test_mujocos_own_error_comes_first_with_its_element_and_line(tmp_path) -> None:
    """A malformed <limit> is MuJoCo's refusal; the bad inertia is named after it."""
    bad = _joint("ja", "a", 'effort="x" velocity="1"')
    body = "\n".join([_BASE, _link("a"), _link("plate", izz="0.05"), bad, _joint("jp", "plate")])
    with pytest.raises(ValidateError) as caught:
        crosscheck.run(_write(tmp_path, body), n=5)
    said = str(caught.value)
    assert said.index("does not compile in MuJoCo: bad format in attribute 'effort'") < said.index(
        "the file also has: link 'plate': principal moments"
    )
    assert "(<limit>, line 6)" in said and said.endswith("correct <limit> at line 6 in the file")


def test_mujocos_hint_is_kept_and_its_fix_given(tmp_path) -> None:
    body = "\n".join([_BASE, _link("plate", izz="0.05"), _joint("jp", "plate")])
    with pytest.raises(ValidateError) as caught:
        crosscheck.run(_write(tmp_path, body), n=5)
    said = str(caught.value)
    assert "inertia must satisfy A + B >= C; use 'balanceinertia' to fix (element 'plate')" in said
    assert 'balanceinertia="true"' in said and "Element name" not in said


def test_round_off_in_a_b_c_is_no_defect(tmp_path) -> None:
    """A thin plate written exactly, A + B = C: numpy's eigenvalues come 5.55e-17 short."""
    plate = _link("plate", ixx="0.1", iyy="0.2", izz="0.3")
    path = _write(tmp_path, "\n".join([_BASE, plate, _joint("jp", "plate")]))
    assert refusals.inertia_defects(path) == ()
    # Beyond round-off it is one (and a negative control of the tolerance).
    plate = _link("plate", ixx="0.1", iyy="0.2", izz="0.3000001")
    path = _write(tmp_path, "\n".join([_BASE, plate, _joint("jp", "plate")]))
    (defect,) = refusals.inertia_defects(path)
    assert "violate A + B >= C by 1e-07" in defect


def test_whitespace_before_the_xml_declaration_is_read(tmp_path) -> None:
    body = "\n".join([_BASE, _link("a"), _joint("ja", "a")])
    path = _write(tmp_path, body, before="\n\n  ")
    assert crosscheck.model_format(path) == "urdf"
    assert crosscheck.run(path, n=5).passed


def test_a_package_not_found_names_package_dir(tmp_path) -> None:
    body = "\n".join([_BASE.replace(
        "/>", '><visual><geometry><mesh filename="package://nowhere/m.stl"/></geometry>'
        "</visual></link>"), _link("a"), _joint("ja", "a")])  # fmt: skip
    with pytest.raises(ValidateError, match=r"package://nowhere/ .*pass --package-dir DIR"):
        crosscheck.run(_write(tmp_path, body), n=5)


def test_a_package_beside_the_urdf_is_found(tmp_path) -> None:
    """pybullet_data's franka_panda writes package://meshes/ for its own meshes folder."""
    (tmp_path / "meshes").mkdir()
    body = "\n".join([_BASE.replace(
        "/>", '><visual><geometry><mesh filename="package://meshes/m.obj"/></geometry>'
        "</visual></link>"), _link("a"), _joint("ja", "a")])  # fmt: skip
    (tmp_path / "meshes" / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                               "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")  # fmt: skip
    assert crosscheck.run(_write(tmp_path, body), n=5).passed


def test_a_mesh_whose_file_is_missing_is_dropped_not_the_robot(tmp_path) -> None:
    """pybullet_data's kuka_iiwa/model_for_sdf.urdf names meshes/coarse/ it does not ship:
    MuJoCo could not open the file and refused the robot, which Pinocchio loads."""
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                               "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")  # fmt: skip
    a = _link("a").replace("</link>", (
        '<visual><geometry><mesh filename="meshes/m.obj"/></geometry></visual>'
        '<collision><geometry><mesh filename="meshes/coarse/m.obj"/></geometry></collision>'
        "</link>"))  # fmt: skip
    r = crosscheck.run(_write(tmp_path, "\n".join([_BASE, a, _joint("ja", "a")])), n=5)
    assert r.passed
    (note,) = [n for n in r.notes if "dropped" in n]
    # The missing file alone, though the visual mesh shares its stem (MuJoCo's mesh name).
    assert "a: m.obj (its file is missing)" in note and "1 visual or collision mesh" in note


@pytest.mark.parametrize(
    ("joint", "said"),
    [  # pybullet_data's humanoid_fixed.xml, swimmer.xml
        ('<joint name="j" type="fixed"/>', "invalid keyword: 'fixed' (<joint>, line 3)"),
        ('<joint name="j" collision="x"/>',
         "Schema violation: unrecognized attribute: 'collision' (<joint>, line 3)"),
    ],
)  # fmt: skip
def test_an_mjcf_refusal_names_the_element_its_line_and_the_fix(tmp_path, joint, said) -> None:
    path = tmp_path / "m.xml"
    path.write_text(
        '<mujoco model="m">\n<worldbody><body name="b">\n'
        f'{joint}\n<geom type="sphere" size="0.1"/></body></worldbody>\n</mujoco>\n'
    )
    with pytest.raises(ValidateError) as refused:
        crosscheck.run(path, n=5)
    assert str(refused.value) == (
        f"model file {path} does not compile in MuJoCo: {said}; correct <joint> at line 3 "
        "in the file"
    )


def test_a_file_that_is_not_xml_names_the_line_to_correct(tmp_path) -> None:
    """pybullet_data's humanoid/humanoid.urdf: an invalid token at line 288."""
    path = _write(tmp_path, "\n".join([_BASE, _link("a"), "<<", _joint("ja", "a")]))
    with pytest.raises(ValidateError, match=r"is not readable XML: not well-formed \(invalid "
                       r"token\): line 5, column 1; correct the XML at line 5$"):  # fmt: skip
        crosscheck.run(path, n=5)
