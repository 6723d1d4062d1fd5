"""Several top-level bodies (issue 19): Pinocchio's MJCF parser reads only the first.

Both libraries load such a file, so it is cross-checked, not refused: the joints both
read are compared, and what Pinocchio dropped is a finding of its reading. A dropped body
with a joint fails the rigid-body check with MuJoCo's torque on that joint; one without
joints is welded to the world and moves no torque: a note, and the check passes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from validate import crosscheck
from validate.checks.check import CheckId, find
from validate.crosscheck import sweep, toplevel

_ARM = """
    <body name="arm" pos="0 0 1">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.05" mass="1"/>
      <body name="fore" pos="0 0 -0.5">
        <joint name="elbow" type="hinge" axis="0 1 0"/>
        <geom type="sphere" size="0.05" mass="0.5"/>
      </body>
    </body>"""
# A 2 kg cart on a horizontal slide: MuJoCo's rigid-body force on it is 2 kg * qdd.
_CART = """
    <body name="cart" pos="1 0 1">
      <joint name="rail" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.1 0.1 0.1" mass="2"/>
    </body>"""
_POST = """
    <body name="post" pos="2 0 1"><geom type="box" size="0.1 0.1 0.1" mass="3"/></body>"""


def _write(tmp_path: Path, *bodies: str) -> Path:
    path = tmp_path / "m.xml"
    path.write_text(f"<mujoco><worldbody>{''.join(bodies)}\n</worldbody></mujoco>\n")
    return path


def test_pinocchio_reads_only_the_first_top_level_body(tmp_path) -> None:
    """What the module's premise rests on, asked of Pinocchio itself."""
    model = pin.buildModelFromMJCF(str(_write(tmp_path, _ARM, _CART, _POST)))
    assert list(model.names) == ["universe", "shoulder", "elbow"]
    assert {f.name for f in model.frames}.isdisjoint({"cart", "post"})


def test_a_dropped_joint_fails_with_mujocos_torque_on_it(tmp_path) -> None:
    result = crosscheck.run(_write(tmp_path, _ARM, _CART, _POST), n=200)
    assert not result.passed and result.joints == ("shoulder", "elbow")
    assert result.dropped is not None
    assert result.dropped.bodies == ("cart", "post") and result.dropped.joints == ("rail",)
    # Joint columns in MuJoCo's order: shoulder, elbow, rail; the force on the cart is m qdd.
    qdd = crosscheck.sample_states(
        [(-np.pi, np.pi)] * 3, n=200, seed=0, qd_max=crosscheck.QD_MAX, qdd_max=crosscheck.QDD_MAX
    )[2]
    expected = 2.0 * float(np.abs(qdd[:, 2]).max())
    assert result.dropped.torque == pytest.approx(expected, rel=1e-12)
    rigid = find(result.checks, CheckId.CROSSCHECK_RIGID_BODY)
    assert rigid.value == result.dropped.torque and rigid.cause == toplevel.CAUSE
    # The joints both read agree: the failure is the dropped joint alone.
    assert result.remaining.max <= result.bound
    verdict = result.verdict()
    assert verdict.startswith("FAIL: crosscheck: rigid-body dynamics after attribution")
    assert "reads only the first top-level body ('arm'): it drops 'cart', 'post'" in verdict
    assert "with joint rail, on which MuJoCo's rigid-body torques reach" in verdict


def test_a_dropped_body_without_joints_is_a_note_and_passes(tmp_path) -> None:
    result = crosscheck.run(_write(tmp_path, _ARM, _POST), n=100)
    assert result.passed, result.verdict()
    assert result.dropped is not None and result.dropped.joints == ()
    assert any("it drops 'post', without joints: welded" in note for note in result.notes)


def test_one_top_level_body_drops_nothing(tmp_path) -> None:
    result = crosscheck.run(_write(tmp_path, _ARM), n=50)
    assert result.passed and result.dropped is None


def test_a_sweeps_row_says_what_pinocchio_dropped(tmp_path) -> None:
    found = sweep.sweep(models={"m.xml": _write(tmp_path, _ARM, _CART)}, root=tmp_path, n=50)
    (row,) = found.rows
    assert row.verdict == "FAIL" and "it drops 'cart' with joint rail" in row.where
