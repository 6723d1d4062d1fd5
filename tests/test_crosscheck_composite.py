"""Bodies with several joints: Pinocchio's MJCF parser merges them into one composite
joint, which the cross-check splits into MuJoCo's joints by name and order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from validate import crosscheck
from validate.engines import pinocchio_model
from validate.errors import ValidateError

DM_CONTROL = Path(__file__).parent / "data" / "dm_control"
# A planar body like dm_control's hopper torso: two slides and a hinge on one body, with
# a leg on a hinge below it; off-axis inertias and joint positions so every term counts.
PLANAR = """<mujoco><worldbody><body name="torso" pos="0 0 1">
  <joint name="rootx" type="slide" axis="1 0 0" pos="0.1 0 0"/>
  <joint name="rootz" type="slide" axis="0 0 1"/>
  <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0.2"/>
  <inertial pos="0.05 0 0.1" mass="3" fullinertia="0.1 0.2 0.15 0.01 0.02 0.005"/>
  <body name="leg" pos="0 0 -0.3">
    <joint name="hip" type="hinge" axis="0 1 0"/>
    <inertial pos="0 0 -0.2" mass="1" diaginertia="0.02 0.02 0.001"/>
  </body>
</body></worldbody></mujoco>
"""
# Round-off: RNEA on the composite and on its sub-joints chained does the same products
# in another association, ~1e-16 relative each; 1e-12 of the torques' scale leaves four
# orders of margin and is far below any real difference of a placement or an inertia.
SPLIT_RTOL = 1e-12


def _write(tmp_path: Path, text: str, name: str = "m.xml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_split_model_is_the_composite_one(tmp_path) -> None:
    """Same q and v, same RNEA to round-off, the joints named as MuJoCo names them."""
    path = _write(tmp_path, PLANAR)
    merged = pin.buildModelFromMJCF(str(path))
    assert merged.joints[1].shortname() == "JointModelComposite"
    split = pinocchio_model.load(path, fmt="mjcf")
    assert list(split.names)[1:] == ["rootx", "rootz", "rooty", "hip"]
    assert (split.nq, split.nv) == (merged.nq, merged.nv)
    rng = np.random.default_rng(0)
    a, b = merged.createData(), split.createData()
    for _ in range(100):
        q, v, dv = (rng.uniform(-2, 2, merged.nv) for _ in range(3))
        tau = pin.rnea(merged, a, q, v, dv)
        err = np.abs(pin.rnea(split, b, q, v, dv) - tau).max()
        assert err <= SPLIT_RTOL * max(1.0, float(np.abs(tau).max()))


def test_a_planar_body_with_three_joints_passes(tmp_path) -> None:
    r = crosscheck.run(_write(tmp_path, PLANAR), n=200)
    assert r.passed, r.verdict()
    assert r.joints == ("rootx", "rootz", "rooty", "hip")
    assert r.remaining.max <= r.bound and not r.differences


def test_the_body_by_body_comparison_names_a_composite_bodys_joint(tmp_path) -> None:
    """A torso 10 % heavier in MuJoCo's reading: the row is the torso on its last joint."""
    _write(tmp_path, PLANAR)
    heavier = PLANAR.replace('mass="3"', 'mass="3.3"')
    r = crosscheck.run(_write(tmp_path, heavier, "heavy.xml"), against=tmp_path / "m.xml", n=200)
    assert not r.passed
    first = r.differences[0]
    assert (first.body, first.joint, first.quantity) == ("torso", "rooty", "mass")


@pytest.mark.parametrize("name", ["hopper", "walker"])
def test_dm_control_planar_walkers_pass(name) -> None:
    r = crosscheck.run(DM_CONTROL / f"{name}.xml", n=200)
    assert r.passed, r.verdict()
    assert r.joints[:3] in (("rootx", "rootz", "rooty"), ("rootz", "rootx", "rooty"))


def test_a_ball_joint_is_refused_naming_it_and_the_remedy(tmp_path) -> None:
    text = "<mujoco><worldbody><body name='b'><joint name='root' type='ball'/><geom size='0.1'/>"
    path = _write(tmp_path, text + "</body></worldbody></mujoco>")
    with pytest.raises(ValidateError, match=r"joint 'root' is a ball joint; .* replace it by"):
        crosscheck.run(path, n=10)


def test_dm_control_cheetah_fails_naming_settotalmass() -> None:
    """cheetah.xml sets <compiler settotalmass="14">, which Pinocchio's parser ignores."""
    r = crosscheck.run(DM_CONTROL / "cheetah.xml", n=200)
    assert not r.passed and r.remaining.max > 1.0
    assert 'ignores <compiler settotalmass="14">' in r.differences[0].cause
    assert 'settotalmass="14"' in r.verdict()
