"""Welded bodies merged into the body their joint moves (engines/inertial.py), as the
cross-check compares them with Pinocchio's: the mass, the centre of mass and the inertia
about it, by the parallel-axis theorem, against MuJoCo's own fusion and a hand computation."""

from __future__ import annotations

import mujoco
import numpy as np

from validate.engines import inertial

# A jointed body, a welded bracket turned every way with an inertia off its principal
# axes, a tool welded to the bracket with a full inertia, and a second jointed body
# (not merged): masses at different points of a placed and turned frame.
WELDED = """<mujoco><compiler fusestatic="{fuse}"/><worldbody>
<body name="arm" pos="0.1 0.2 0.3" euler="0.3 0.2 0.1">
  <joint name="hinge" type="hinge" axis="0 0 1"/>
  <inertial pos="0.2 0 0.1" mass="1" diaginertia="0.01 0.02 0.03"/>
  <body name="bracket" pos="0.5 0.1 0" euler="0.5 -0.4 1.0">
    <inertial pos="0.1 0 0.05" quat="0.9 0.1 0.3 0.2" mass="2" diaginertia="0.04 0.05 0.07"/>
    <body name="tool" pos="0 0.3 -0.2">
      <inertial pos="0 0 0.2" mass="0.5" fullinertia="0.002 0.003 0.004 0.0001 0.0002 0.0003"/>
    </body>
  </body>
  <body name="tip">
    <joint name="wrist" type="hinge"/>
    <inertial pos="1 0 0" mass="0.1" diaginertia="1e-3 1e-3 1e-3"/>
  </body>
</body></worldbody></mujoco>"""
# MuJoCo's fusion diagonalizes the summed inertia (mju_eig3, iterated to about 1e-12 of
# its scale at worst) and ximat turns it back: 3e-15 kg*m^2 apart on these 0.25 kg*m^2
# inertias. A wrong parallel-axis term moves them by m r^2, 0.1 kg*m^2 here.
FUSION_RTOL = 1e-12


def _bodies(xml: str) -> dict[str, inertial.JointBody]:
    return inertial.mujoco_bodies(mujoco.MjModel.from_xml_string(xml))


def test_welded_bodies_merge_as_mujoco_fuses_them(assert_close) -> None:
    apart, fused = _bodies(WELDED.format(fuse="false")), _bodies(WELDED.format(fuse="true"))
    merged, one = apart["hinge"], fused["hinge"]
    assert merged.bodies == ("arm", "bracket", "tool") and one.bodies == ("arm",)
    scale = float(np.abs(one.inertia).max())
    assert merged.mass == one.mass == 3.5
    assert_close(merged.com, one.com, rtol=0, atol=FUSION_RTOL,
                 msg="COM of the welded bodies [m], merged and fused")  # fmt: skip
    assert_close(merged.inertia, one.inertia, rtol=0, atol=FUSION_RTOL * scale,
                 msg="inertia about the merged COM, merged and fused")  # fmt: skip
    # The jointed body is its own: nothing of it is merged into the hinge's.
    assert apart["wrist"].bodies == ("tip",) and apart["wrist"].mass == 0.1


# Two bodies on one hinge: 1 kg at (1, 0, 0), 3 kg at (0, 2, 0), each with 0.1 kg*m^2 about
# every axis through its own centre.
TWO_MASSES = """<mujoco><worldbody><body name="a"><joint name="j" axis="0 0 1"/>
  <inertial pos="1 0 0" mass="1" diaginertia="0.1 0.1 0.1"/>
  <body name="b"><inertial pos="0 2 0" mass="3" diaginertia="0.1 0.1 0.1"/></body>
</body></worldbody></mujoco>"""
# Sums and products of a few numbers of size <= 4, most of them exact in binary.
HAND_ATOL = 1e-14


def test_two_welded_masses_by_hand(assert_close) -> None:
    """COM (0.25, 1.5, 0); about it a at (0.75, -1.5, 0), b at (-0.25, 0.5, 0):
    Ixx = 1 * 1.5^2 + 3 * 0.5^2 = 3, Iyy = 0.75^2 + 3 * 0.25^2 = 0.75,
    Izz = 3.75 (= m_a m_b / (m_a + m_b) |a - b|^2 = 0.75 * 5), Ixy = -(1 * 0.75 * -1.5 +
    3 * -0.25 * 0.5) = 1.5, plus each body's own 0.1 on the diagonal twice."""
    (j,) = _bodies(TWO_MASSES).values()
    assert j.mass == 4.0
    assert_close(j.com, [0.25, 1.5, 0.0], rtol=0, atol=HAND_ATOL, msg="COM [m]")
    expected = np.array([[3.0, 1.5, 0.0], [1.5, 0.75, 0.0], [0.0, 0.0, 3.75]]) + 0.2 * np.eye(3)
    assert_close(j.inertia, expected, rtol=0, atol=HAND_ATOL,
                 msg="inertia about the merged COM [kg*m^2]")  # fmt: skip
