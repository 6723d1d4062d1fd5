"""The run's RNEA: Pinocchio's algorithm on MuJoCo's compiled model (pinocchio_model.from_mujoco).

It must be MuJoCo's rigid-body dynamics to round-off on any model of hinges and slides
(an example-robot-data arm, a model of every placement the builder composes), satisfy
Pinocchio's own identities, and refuse what it does not map in one line.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from validate.crosscheck import erd
from validate.engines import mujoco_arm, mujoco_model, pinocchio_model
from validate.errors import ValidateError

EPS = float(np.finfo(float).eps)
# Two recursive float64 algorithms (MuJoCo's mj_inverse, Pinocchio's RNEA) on the same
# parameters differ by round-off only: measured 1.1e-13 N*m on UR5's 131 N*m (4 eps of the
# torque scale), 1.4e-13 N*m on talos_reduced's 32 joints. 1e-12 of the scale is 4500 eps,
# a thousand times above that and three decades under the 1e-9 relative that a 1e-9
# relative error of one mass, length or inertia (or a dropped inertial rotation) gives.
ROUNDOFF_RTOL = 1e-12
# Effects RNEA does not have and mj_inverse does: off in MuJoCo for the comparison.
RIGID_BODY_ONLY = ("contacts", "constraints", "damping", "springs")

# Every placement the builder composes: rotated bodies, a rotated and offset inertial,
# two hinges on one body (turned in turn about their own anchors), unaligned and negative
# axes, a slide, hinge and slide `ref` (MuJoCo turns by qpos - ref), a welded child with
# its own mass, a static body and armature; gravity off its axes.
GENERAL = """<mujoco><option gravity="1.5 -3 -9"/>
<worldbody>
  <body name="pedestal" pos="0 0 -1"><inertial pos="0 0 0" mass="50" diaginertia="1 1 1"/></body>
  <body name="base" pos="0.1 0.2 0.3" quat="0.9 0.1 0.3 -0.2">
    <joint name="yaw" type="hinge" axis="0 0 1" pos="0.05 0 0" armature="0.02" ref="0.4"/>
    <joint name="tilt" type="hinge" axis="1 1 0" pos="0 0.1 0"/>
    <inertial pos="0.1 -0.05 0.2" quat="0.7 0.2 -0.1 0.4" mass="1.3" diaginertia="0.03 0.02 0.015"/>
    <body name="carriage" pos="0.3 0 0" euler="0.2 -0.4 0.1">
      <joint name="rail" type="slide" axis="0 -1 0.5" ref="0.1" armature="0.3"/>
      <inertial pos="0 0.05 0" mass="0.7" diaginertia="0.004 0.003 0.002"/>
      <body name="bracket" pos="0 0 0.2" quat="0 0 0 1">
        <inertial pos="0.02 0 0" quat="0.5 0.5 0.5 0.5" mass="0.4" diaginertia="0.002 0.001 0.001"/>
        <body name="forearm" pos="0.1 0 0">
          <joint name="elbow" type="hinge" axis="0 -1 0" pos="0 0 0.05"/>
          <inertial pos="0.2 0 0" mass="0.9" diaginertia="0.01 0.008 0.004"/>
        </body>
      </body>
    </body>
  </body>
</worldbody></mujoco>
"""


def _states(nq: int, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (n, nq)),
        rng.uniform(-5.0, 5.0, (n, nq)),
        rng.uniform(-20.0, 20.0, (n, nq)),
    )


def _compare_with_mj_inverse(model: mujoco.MjModel, n: int = 100, seed: int = 7) -> None:
    rigid = mujoco_model.switched_off(model, RIGID_BODY_ONLY)
    built = pinocchio_model.from_mujoco(rigid)
    q, qd, qdd = _states(model.nv, n, seed)
    tau_mj = mujoco_model.inverse(rigid, q, qd, qdd).tau
    tau_pin = pinocchio_model.rnea(built, q, qd, qdd)
    scale = float(np.abs(tau_mj).max())
    gap = float(np.abs(tau_pin - tau_mj).max())
    assert gap <= ROUNDOFF_RTOL * scale, f"RNEA vs mj_inverse {gap:.3g} N*m of {scale:.3g}"


def test_rnea_of_ur5_is_mj_inverse_to_roundoff() -> None:
    model, _ = mujoco_model.load(erd.find("ur5_robot"), package_dirs=erd.package_dirs())
    assert model.nv == 6
    _compare_with_mj_inverse(model)


def test_rnea_of_every_placement_is_mj_inverse_to_roundoff() -> None:
    model = mujoco.MjModel.from_xml_string(GENERAL)
    built = pinocchio_model.from_mujoco(model)
    assert list(pinocchio_model.layout(built)) == ["yaw", "tilt", "rail", "elbow"]
    assert built.armature.tolist() == model.dof_armature.tolist()
    assert pinocchio_model.gravity(built) == (1.5, -3.0, -9.0)
    _compare_with_mj_inverse(model)


def test_disabled_gravity_is_zero_gravity() -> None:
    model = mujoco.MjModel.from_xml_string(GENERAL)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_GRAVITY
    assert pinocchio_model.gravity(pinocchio_model.from_mujoco(model)) == (0.0, 0.0, 0.0)
    _compare_with_mj_inverse(model)


def test_shipped_arm_rnea_is_mj_inverse_to_roundoff(model_path) -> None:
    _compare_with_mj_inverse(mujoco_arm.load(model_path), n=1000)


@pytest.mark.parametrize("robot", ["ur5_robot", "general"])
def test_pinocchios_identities_hold_on_the_compiled_build(robot) -> None:
    """As Pinocchio's own tests: nonLinearEffects is RNEA at zero acceleration, and
    CRBA's M times the acceleration plus it is RNEA (each a different algorithm, so equal
    to round-off: ROUNDOFF_RTOL of the torque scale)."""
    if robot == "general":
        model = mujoco.MjModel.from_xml_string(GENERAL)
    else:
        model, _ = mujoco_model.load(erd.find(robot), package_dirs=erd.package_dirs())
    built = pinocchio_model.from_mujoco(model)
    data = built.createData()
    for q, qd, qdd in zip(*_states(model.nv, 50, 11), strict=True):
        tau = pin.rnea(built, data, q, qd, qdd).copy()
        nle = pin.nonLinearEffects(built, data, q, qd).copy()
        bias = pin.rnea(built, data, q, qd, np.zeros(built.nv)).copy()
        upper = np.triu(pin.crba(built, data, q))
        mass = upper + np.triu(upper, 1).T
        scale = max(float(np.abs(tau).max()), float(np.abs(mass @ qdd).max()), 1.0)
        assert np.abs(nle - bias).max() <= ROUNDOFF_RTOL * scale
        assert np.abs(mass @ qdd + nle - tau).max() <= ROUNDOFF_RTOL * scale


@pytest.mark.parametrize("joint", ["free", "ball"])
def test_free_and_ball_joints_are_refused_in_one_line(joint) -> None:
    text = (
        f'<mujoco><worldbody><body name="b"><joint name="j" type="{joint}"/>'
        '<geom size="0.1"/></body></worldbody></mujoco>'
    )
    with pytest.raises(ValidateError) as refused:
        pinocchio_model.from_mujoco(mujoco.MjModel.from_xml_string(text))
    message = str(refused.value)
    assert "\n" not in message and f"'j' is a {joint} joint" in message
    assert "hinge and slide joints only" in message
