"""`crosscheck --against` compares the robots, not only their torques.

The pair of tests/test_crosscheck_parity.py (a 3-link URDF and MuJoCo's conversion of
it): a joint origin moved 1 mm along its parent's axis moves no torque above the bound
yet fails, naming the joint, not a body below it; so do a 1 mm move across the axis, an
axis turned by 1e-3 rad and a changed limit. A conversion differing only in the 6th
significant digit of every number passes."""

from __future__ import annotations

import math
import re

import mujoco
import pytest
import test_crosscheck_parity as parity

from validate import crosscheck
from validate.checks.check import CheckId, find
from validate.render import text as text_render

URDF = parity.URDF
files = parity.files  # the URDF and MuJoCo's conversion of it, a fixture
N = 50
ELBOW = 'name="elbow" range="-2.5 2.5" actuatorfrcrange="-100 100" axis="0 1 0"'
FAULTS = {
    # The elbow's body is placed in the upper arm, whose z is the shoulder's axis.
    "along the parent's axis": ('pos="0 0.05 0.3"', 'pos="0 0.05 0.301"', "origin"),
    "across the axis": ('pos="0 0.05 0.3"', 'pos="0.001 0.05 0.3"', "origin"),
    "axis turned 1e-3 rad": (ELBOW, ELBOW.replace('axis="0 1 0"', 'axis="0 1 0.001"'), "axis"),
    "limit": ('range="-2.5 2.5"', 'range="-2.5 2.4"', "limits"),
}


def test_the_faithful_conversion_passes(files) -> None:
    urdf, mjcf = files
    r = crosscheck.run(mjcf, against=urdf, n=N)
    k = r.kinematics
    assert r.passed and k is not None and k.agree and k.closest is not None
    c = find(r.checks, CheckId.CROSSCHECK_KINEMATICS)
    assert c.passed and "significant digits" in c.reason
    assert k.closest.value < 0.1 * k.closest.bound  # measured: 0.007 of its bound


@pytest.mark.parametrize("fault", list(FAULTS))
def test_a_changed_joint_fails_naming_it(files, tmp_path, fault) -> None:
    urdf, mjcf = files
    old, new, quantity = FAULTS[fault]
    text = mjcf.read_text()
    assert text.count(old) == 1
    wrong = tmp_path / "wrong.xml"
    wrong.write_text(text.replace(old, new))
    r = crosscheck.run(wrong, against=urdf, n=N)
    k = r.kinematics
    assert not r.passed and k is not None and not k.agree
    first = k.mismatches[0]
    assert (first.subject, first.quantity) == ("joint elbow", quantity)
    assert not find(r.checks, CheckId.CROSSCHECK_KINEMATICS).passed
    verdict = r.verdict()
    assert f"joint elbow's {quantity}" in verdict
    assert verdict.index("joint elbow") < verdict.index("mj_inverse and RNEA")
    # The terminal says what to edit, as the page's banner does.
    said = text_render.crosscheck(r).splitlines()[-1]
    assert said.startswith("to make them the same robot, edit in wrong.xml the ") and (
        "joint elbow" in said
    )
    if fault == "along the parent's axis":  # the torques cannot see it
        assert find(r.checks, CheckId.CROSSCHECK_RIGID_BODY).passed
        assert "the torques agree, the kinematics do not: joint elbow's origin is 1 mm" in verdict
        assert first.value == pytest.approx(1e-3, rel=1e-3)
        # Every body below moved with it: listed after it, not blamed.
        assert {m.subject for m in k.mismatches[1:]} >= {"joint wrist_joint", "body 'fore'"}


def _long_digits(text: str) -> str:
    """Every nonzero number given ~0.5 units of its 6th significant digit more, written
    with 12: the converter's 6 digits round each by nearly the most they can."""

    def longer(match: re.Match[str]) -> str:
        x = float(match.group())
        if x == 0:
            return match.group()
        unit = 10.0 ** (math.floor(math.log10(abs(x))) - 5)
        return f"{x + math.copysign(0.4999 * unit, x):.12g}"

    return re.sub(r"(?<=[\s\"])-?\d+\.?\d*(?=[\s\"])", longer, text)


def test_a_pair_differing_only_in_the_6th_digit_passes(tmp_path) -> None:
    urdf, mjcf = tmp_path / "long.urdf", tmp_path / "long.xml"
    text = _long_digits(URDF)
    assert text != URDF and 'mass value="1.50000499' in text
    urdf.write_text(text)
    mujoco.mj_saveLastXML(str(mjcf), mujoco.MjModel.from_xml_path(str(urdf)))
    r = crosscheck.run(mjcf, against=urdf, n=N)
    k = r.kinematics
    assert k is not None and k.closest is not None
    assert r.passed and k.agree, r.verdict()
    assert k.closest.value > 1e-3 * k.closest.bound  # the rounding is there


def test_one_file_has_no_kinematics(files) -> None:
    _, mjcf = files
    r = crosscheck.run(mjcf, n=20)
    assert r.kinematics is None and "kinematics" not in r.json_fields()
    assert CheckId.CROSSCHECK_KINEMATICS not in [c.name for c in r.checks]
