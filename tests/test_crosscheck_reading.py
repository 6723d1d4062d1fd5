"""A third reading says which library misread the file (issue 19 item 4).

MuJoCo's compiler on the file as Pinocchio's parser reads it (a known parser difference
applied to the MjSpec) confirms the cause when it gives Pinocchio's body, named on every
inertial row of that body; the masses the file writes tell who read a mass as the file
states. Minimal files, written here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from validate import crosscheck
from validate.crosscheck import reading
from validate.crosscheck.bodies import Difference
from validate.engines.inertial import JointBody

_HINGE = '<joint name="j" type="hinge" axis="0 1 0"/>'
_HEAVY = '<default><default class="heavy"><geom mass="2"/></default></default>'


def _mjcf(tmp_path: Path, body: str, head: str = "") -> Path:
    path = tmp_path / "m.xml"
    path.write_text(
        f'<mujoco>{head}<worldbody><body name="link" pos="0 0 1">{_HINGE}{body}</body>'
        "</worldbody></mujoco>\n"
    )
    return path


def _failing(path: Path) -> crosscheck.Crosscheck:
    result = crosscheck.run(path, n=50)
    assert not result.passed and result.differences, result.verdict()
    return result


def test_visual_geoms_confirmed_and_named_on_every_inertial_row(tmp_path) -> None:
    """A visual geom's 1 kg beside a colliding 1 kg: mass, centre and inertia all differ,
    and every row of the body carries the cause, whichever the verdict names."""
    path = _mjcf(tmp_path, '<geom type="sphere" size="0.05" pos="0 0 -0.2" mass="1"/>'
                 '<geom type="sphere" size="0.05" pos="0.1 0 -0.4" mass="1" contype="0" '
                 'conaffinity="0"/>')  # fmt: skip
    result = _failing(path)
    rows = {d.quantity: d for d in result.differences}
    assert {"mass", "centre of mass", "rotational inertia"} <= set(rows)
    for d in rows.values():
        if d.quantity in ("mass", "centre of mass", "rotational inertia"):
            assert d.confirmed and "ignores the mass of geoms with contype = conaffinity" in d.cause
    mass = rows["mass"]
    assert mass.reading == (
        "Pinocchio's MJCF parser read it as 1 kg, as MuJoCo's compiler does with the geoms "
        "of contype = conaffinity = 0 left out; MuJoCo read it as 2 kg as the file states"
    )
    first = result.differences[0].short()
    assert "MuJoCo read it" in first and ", because Pinocchio's MJCF parser ignores" in first
    assert first in result.verdict()


def test_a_default_class_mass_confirmed(tmp_path) -> None:
    path = _mjcf(tmp_path, '<geom class="heavy" type="sphere" size="0.05" pos="0 0 -0.2"/>',
                 head=_HEAVY)  # fmt: skip
    mass = {d.quantity: d for d in _failing(path).differences}["mass"]
    volume = 4 / 3 * np.pi * 0.05**3  # Pinocchio: the sphere at density 1000
    assert mass.pinocchio == pytest.approx(1000 * volume, rel=1e-12) and mass.mujoco == 2.0
    assert "with the geom masses set in <default> classes left out (density 1000)" in mass.reading
    assert mass.reading.endswith("MuJoCo read it as 2 kg as the file states") and mass.confirmed


def test_settotalmass_is_what_mujocos_compiler_is_documented_to_make_of_it(tmp_path) -> None:
    path = _mjcf(tmp_path, '<geom type="sphere" size="0.05" pos="0 0 -0.2" mass="1"/>',
                 head='<compiler settotalmass="3"/>')  # fmt: skip
    mass = {d.quantity: d for d in _failing(path).differences}["mass"]
    assert mass.reading == (
        "Pinocchio's MJCF parser read it as 1 kg, as MuJoCo's compiler does with no "
        "<compiler settotalmass>; MuJoCo read it as 3 kg as its compiler is documented to "
        'make of <compiler settotalmass="3">'
    )
    assert 'ignores <compiler settotalmass="3">' in mass.cause


def test_stated_masses_are_what_the_file_writes(tmp_path) -> None:
    path = tmp_path / "s.xml"
    path.write_text(
        '<mujoco><compiler boundmass="0.2"/><default><default class="c"><geom mass="0.7"/>'
        "</default></default><worldbody>"
        '<body name="explicit"><inertial pos="0 0 0" mass="1.5" diaginertia="1 1 1"/></body>'
        '<body name="geoms"><geom size="0.1" mass="0.3"/><geom class="c" size="0.1"/></body>'
        '<body name="density"><geom size="0.1"/></body>'
        '<body name="bounded"><geom size="0.1" mass="0.01"/></body>'
        "</worldbody></mujoco>"
    )
    stated = reading.stated_masses(path, "mjcf")
    # The density's body is left out: its mass is the volume's, not written.
    assert stated == {"explicit": 1.5, "geoms": pytest.approx(1.0), "bounded": 0.2}
    urdf = tmp_path / "s.urdf"
    urdf.write_text('<robot name="r"><link name="a"><inertial><mass value="2"/></inertial></link>'
                    '<link name="b"/></robot>')  # fmt: skip
    assert reading.stated_masses(urdf, "urdf") == {"a": 2.0, "b": 0.0}


def _body(mass: float) -> JointBody:
    zero = np.zeros(3)
    return JointBody("j", "", ("a",), mass, zero, np.eye(3), zero, np.array([0.0, 1, 0]))


@pytest.mark.parametrize(
    ("mj", "pin", "said"),
    [
        (2.0, 3.0,
         "Pinocchio's URDF parser read it as 3 kg; MuJoCo read it as the file states (2 kg)"),
        (3.0, 2.0,
         "MuJoCo read it as 3 kg; Pinocchio's URDF parser read it as the file states (2 kg)"),
        (3.0, 4.0, ""),  # neither is what the file states: no one is said to be right
    ],
    ids=["pinocchio-misread", "mujoco-misread", "neither"],
)  # fmt: skip
def test_the_mass_the_file_states_says_who_misread_it(tmp_path, mj, pin, said) -> None:
    urdf = tmp_path / "r.urdf"
    urdf.write_text('<robot name="r"><link name="a"><inertial><mass value="2"/></inertial>'
                    "</link></robot>")  # fmt: skip
    row = Difference("j", "a", "", "mass", "kg", mj, pin, 0.5, "")
    (found,) = reading.explain(
        (row,), {"j": _body(mj)}, {"j": _body(pin)}, path=urdf, fmt="urdf", pin_path=urdf,
        pin_fmt="urdf", rtol=1e-9,
    )  # fmt: skip
    assert found.reading == said and not found.confirmed


def test_two_files_stating_different_masses_are_no_misreading(tmp_path) -> None:
    urdf = tmp_path / "r.urdf"
    urdf.write_text(
        '<robot name="r"><link name="base"/><link name="a"><inertial><origin xyz="0 0 -0.2"/>'
        '<mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
        '</inertial></link><joint name="j" type="continuous"><parent link="base"/>'
        '<child link="a"/><axis xyz="0 1 0"/></joint></robot>'
    )
    mjcf = tmp_path / "r.xml"
    mjcf.write_text(
        f'<mujoco><worldbody><body name="a">{_HINGE}<inertial pos="0 0 -0.2" mass="2.1" '
        'diaginertia="0.01 0.01 0.01"/></body></worldbody></mujoco>'
    )
    result = crosscheck.run(mjcf, against=urdf, n=50)
    mass = {d.quantity: d for d in result.differences}["mass"]
    assert not result.passed
    assert mass.reading == (
        "each library read its file as it states: the two files state different masses"
    )


def test_two_parser_differences_in_one_body_are_confirmed_together(tmp_path) -> None:
    """Neither difference alone gives Pinocchio's body; both at once do, and both are named."""
    path = _mjcf(tmp_path, '<geom class="heavy" type="sphere" size="0.05" pos="0 0 -0.2"/>'
                 '<geom type="sphere" size="0.05" pos="0.1 0 -0.4" mass="1" contype="0" '
                 'conaffinity="0"/>',
                 head=_HEAVY)  # fmt: skip
    mass = {d.quantity: d for d in _failing(path).differences}["mass"]
    assert mass.confirmed
    assert "left out and the geom masses set in <default> classes" in mass.reading
    assert "contype = conaffinity = 0" in mass.cause and "<default> class" in mass.cause
