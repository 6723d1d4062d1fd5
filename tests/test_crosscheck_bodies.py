"""Localization on one file: when a rigid-body gap remains, the body, the quantity, both
values and the likely cause are named."""

from __future__ import annotations

import pytest

from validate import crosscheck

# Pinocchio's MJCF parser ignores the mass of geoms with contype = conaffinity = 0:
# the cart's 1 kg comes from such a geom.
VISUAL_MASS = """<mujoco><worldbody><body name="cart">
  <joint name="slide" type="slide" axis="1 0 0"/>
  <geom type="box" size="0.1 0.1 0.1" mass="1" contype="0" conaffinity="0"/>
  <body name="pole">
    <joint name="hinge" type="hinge" axis="0 1 0"/>
    <inertial pos="0 0 0.5" mass="0.5" diaginertia="0.01 0.01 0.001"/>
  </body>
</body></worldbody></mujoco>
"""
# The same with the cart's geom colliding: both parsers read its mass.
COLLIDING = VISUAL_MASS.replace(' contype="0" conaffinity="0"', "")
# A URDF link without <inertial> but with a collision box: MuJoCo gives it mass from
# the geom (density 1000), Pinocchio none.
MASSLESS = """<robot name="m"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="foot"><collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
  <joint name="hip" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="knee" type="revolute"><parent link="arm"/><child link="foot"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""  # noqa: E501


def test_a_visual_geoms_mass_is_named_with_its_cause(tmp_path) -> None:
    path = tmp_path / "visual.xml"
    path.write_text(VISUAL_MASS)
    r = crosscheck.run(path, n=200)
    assert not r.passed and r.remaining.max > 1.0
    first = r.differences[0]
    assert (first.body, first.joint, first.quantity) == ("cart", "slide", "mass")
    assert (first.mujoco, first.pinocchio) == (1.0, 0.0)
    assert "ignores the mass of geoms with contype = conaffinity = 0" in first.cause
    assert "body 'cart' (joint slide): mass" in r.verdict()
    assert [d.body for d in r.differences] == ["cart"]  # the pole agrees


def test_the_same_model_with_a_colliding_geom_passes(tmp_path) -> None:
    path = tmp_path / "colliding.xml"
    path.write_text(COLLIDING)
    r = crosscheck.run(path, n=200)
    assert r.passed and r.differences == ()


def test_a_massless_body_one_library_fills_is_named(tmp_path) -> None:
    path = tmp_path / "massless.urdf"
    path.write_text(MASSLESS)
    r = crosscheck.run(path, n=200)
    assert not r.passed
    first = r.differences[0]
    assert (first.body, first.quantity, first.pinocchio) == ("foot", "mass", 0.0)
    assert first.mujoco > 0 and "massless body: only MuJoCo gives it mass" in first.cause


# A massless URDF link with a rotational inertia, welded to a moving one: MuJoCo drops
# it (its inertia with it), Pinocchio merges its inertia into the knee's body
# (example-robot-data's bolt has such feet).
MASSLESS_FOOT = """<robot name="f"><link name="base"/>
  <link name="leg"><inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="0.001" iyy="0.001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="foot"><inertial><origin xyz="0 0 0"/><mass value="0"/><inertia ixx="0.0002" iyy="0.0003" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="knee" type="revolute"><parent link="base"/><child link="leg"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="ankle" type="fixed"><parent link="leg"/><child link="foot"/><origin xyz="0 0 -0.2"/></joint>
</robot>
"""  # noqa: E501


def test_a_massless_welded_link_pinocchio_keeps_is_named(tmp_path) -> None:
    path = tmp_path / "foot.urdf"
    path.write_text(MASSLESS_FOOT)
    r = crosscheck.run(path, n=100)
    assert not r.passed
    first = r.differences[0]
    assert (first.body, first.pinocchio_body, first.quantity) == (
        "leg",
        "leg, foot",
        "rotational inertia",
    )
    assert "Pinocchio merges foot into this body" in first.cause


# Two links with masses 1 and 0.5 (3 in all with settotalmass): MuJoCo scales both by 2,
# Pinocchio's MJCF parser keeps 1 and 0.5.
TWO_LINKS = """<mujoco><compiler settotalmass="3"/><worldbody>
  <body name="upper"><joint name="shoulder" axis="0 1 0"/>
    <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.05" mass="1"/>
    <body name="lower" pos="0 0 -0.5"><joint name="elbow" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.04" mass="0.5"/>
    </body>
  </body>
</worldbody></mujoco>
"""
# The same without settotalmass, the links' geom mass set by a <default> class: MuJoCo
# reads 0.7 kg, Pinocchio's MJCF parser the capsules' volume at density 1000.
DEFAULT_MASS = (
    TWO_LINKS.replace('<compiler settotalmass="3"/>', '<default><geom mass="0.7"/></default>')
    .replace(' mass="1"', "")
    .replace(' mass="0.5"', "")
)


def _failed_on_file_cause(tmp_path, text: str, cause: str) -> crosscheck.Crosscheck:
    """Crosschecks `text`: it must FAIL with `cause` on the row the verdict names."""
    path = tmp_path / "m.xml"
    path.write_text(text)
    r = crosscheck.run(path, n=200)
    assert not r.passed and r.remaining.max > r.bound
    assert cause in r.differences[0].cause
    assert r.verdict().startswith("FAIL") and cause in r.verdict()
    return r


def test_settotalmass_fails_naming_it_on_the_verdicts_row(tmp_path) -> None:
    r = _failed_on_file_cause(tmp_path, TWO_LINKS, 'ignores <compiler settotalmass="3">')
    assert r.differences[0].quantity in ("mass", "rotational inertia")
    assert r.differences[0].relative == pytest.approx(0.5)  # 1 against 2 kg: (2 - 1) / 2


def test_a_default_class_geom_mass_fails_naming_it_on_the_verdicts_row(tmp_path) -> None:
    cause = "ignores a geom mass set in a <default> class"
    r = _failed_on_file_cause(tmp_path, DEFAULT_MASS, cause)
    # Every moving body has the cause on its mass row.
    masses = {d.body: d for d in r.differences if d.quantity == "mass"}
    assert set(masses) == {"upper", "lower"}
    assert all(d.mujoco == 0.7 and cause in d.cause for d in masses.values())
