"""Free joints: MuJoCo's free joint and Pinocchio's free flyer, mapped exactly
(validate.engines.free_joint) and cross-checked like hinges and slides."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate import crosscheck
from validate.crosscheck import states
from validate.engines import free_joint, mujoco_model, pinocchio_model
from validate.errors import ValidateError

# A free body with its inertia off its origin and turned, placed and turned itself
# (Pinocchio's parser then places its free flyer somewhere of its own), gravity off the
# axes so that every column of the map counts.
FREE_BODY = """<mujoco><option gravity="0.3 -0.2 -9.81"/><worldbody>
<body name="box" pos="0.1 0.2 1" quat="0.8 0.2 0.3 0.1"><freejoint name="root"/>
<inertial pos="0.05 -0.02 0.03" quat="0.9 0.1 0.3 0.2" mass="2.5" diaginertia="0.03 0.05 0.07"/>
</body></worldbody></mujoco>
"""
# The same with an arm on a hinge below the free base.
FREE_BASE = FREE_BODY.replace(
    "</body></worldbody>",
    """<body name="arm" pos="0.2 0 0"><joint name="h" type="hinge" axis="0 1 0"/>
<inertial pos="0.1 0 0.01" mass="0.7" diaginertia="0.002 0.003 0.004"/></body>
</body></worldbody>""",
)
# Round-off: the map is a rotation, a transposed rotation and a cross product on top of
# RNEA's and mj_inverse's own ~1e-16 relative products; 1e-12 of the torques' scale
# leaves three orders of margin, while a wrong frame or sign is of the order of the
# torques themselves (test_a_wrong_map_fails_the_crosscheck).
MAP_RTOL = 1e-12


def _write(tmp_path: Path, text: str, name: str = "m.xml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text", [FREE_BODY, FREE_BASE], ids=["free-body", "free-base-hinge"])
def test_the_map_makes_mj_inverse_and_rnea_agree_to_round_off(tmp_path, text) -> None:
    """mj_inverse against pin.rnea at random states, through the map alone."""
    path = _write(tmp_path, text)
    mj, _ = mujoco_model.load(path)
    pin_model = pinocchio_model.load(path, fmt="mjcf")
    pin_model.gravity.linear = np.array([0.3, -0.2, -9.81])  # its parser ignores <option>
    joints = mujoco_model.joints(mj, free=True)
    q, qd, qdd = states.model_states(joints, n=300, seed=1, qd_max=5.0, qdd_max=20.0)
    assert q.shape == (300, mj.nq) and qd.shape == qdd.shape == (300, mj.nv)
    assert np.allclose(np.linalg.norm(q[:, 3:7], axis=1), 1.0)
    tau_mj = mujoco_model.inverse(mj, q, qd, qdd).tau
    tau_pin = pinocchio_model.rnea_by_name(pin_model, [j.name for j in joints], q, qd, qdd)
    scale = float(np.abs(tau_mj).max())
    assert scale > 10.0  # gravity and the velocity terms of a 2.5 kg body: not a trivial case
    assert float(np.abs(tau_mj - tau_pin).max()) <= MAP_RTOL * scale


def test_the_map_by_hand_at_one_state() -> None:
    """A body turned a quarter about z: the world's x is the body's y."""
    qpos = np.array([[0.0, 0.0, 0.0, np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]])
    qvel = np.array([[1.0, 0.0, 0.0, 0.0, 0.0, 2.0]])
    qacc = np.zeros((1, 6))
    q, v, a = free_joint.to_pinocchio(qpos, qvel, qacc)
    assert np.allclose(q, [[0, 0, 0, 0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]])
    assert np.allclose(v, [[0.0, -1.0, 0.0, 0.0, 0.0, 2.0]])  # world x = body -y
    # Steady: the world-frame velocity is constant, the local one turns: -w x v_local.
    assert np.allclose(a, [[-2.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    f = free_joint.force_to_mujoco(qpos, np.array([[0.0, 1.0, 0.0, 0.0, 0.0, 3.0]]))
    assert np.allclose(f, [[-1.0, 0.0, 0.0, 0.0, 0.0, 3.0]])


@pytest.mark.parametrize("text", [FREE_BODY, FREE_BASE], ids=["free-body", "free-base-hinge"])
def test_free_bodies_are_crosschecked_and_pass(tmp_path, text) -> None:
    r = crosscheck.run(_write(tmp_path, text), n=200)
    assert r.passed, r.verdict()
    assert r.joints[0] == "root" and r.remaining.max <= r.bound
    assert r.dofs == 6 * (text == FREE_BODY) + 7 * (text == FREE_BASE)
    assert r.torque_scale > 10.0


def test_a_wrong_map_fails_the_crosscheck(tmp_path, monkeypatch) -> None:
    """World-frame linear velocity and acceleration given to Pinocchio unchanged."""

    def unchanged(qpos, qvel, qacc):
        quat = qpos[:, 3:7]
        return np.concatenate([qpos[:, :3], quat[:, 1:], quat[:, :1]], axis=1), qvel, qacc

    monkeypatch.setattr(free_joint, "to_pinocchio", unchanged)
    r = crosscheck.run(_write(tmp_path, FREE_BASE), n=200)
    assert not r.passed and r.remaining.max > 1.0, r.verdict()
    assert r.remaining.worst_joint == "root"


@pytest.mark.parametrize(
    ("old", "new", "body"),
    [('mass="0.7"', 'mass="0.8"', "arm"), ('mass="2.5"', 'mass="2.6"', "box")],
)
def test_against_a_file_with_one_mass_changed_fails_naming_the_body(
    tmp_path, old, new, body
) -> None:
    first = _write(tmp_path, FREE_BASE, "a.xml")
    same = crosscheck.run(first, n=100, against=_write(tmp_path, FREE_BASE, "same.xml"))
    assert same.passed, same.verdict()
    r = crosscheck.run(first, n=100, against=_write(tmp_path, FREE_BASE.replace(old, new), "b.xml"))
    assert not r.passed
    assert r.differences[0].quantity == "mass" and r.differences[0].body == body
    assert f"body '{body}'" in r.verdict()


def test_track_keeps_refusing_free_joints(tmp_path) -> None:
    """The track needs fixed-base arms: joints() without free=True refuses a free joint."""
    mj, _ = mujoco_model.load(_write(tmp_path, FREE_BASE))
    with pytest.raises(ValidateError, match=r"joint 'root' is a free joint; .*slides and hinges"):
        mujoco_model.joints(mj)
    assert [j.kind for j in mujoco_model.joints(mj, free=True)] == ["free", "hinge"]
    assert mj.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE


# Unnamed joints, as pybullet_data's capsule.xml has its free joint: Pinocchio's parser
# names them its own way ("a_free", "cJoint_0", "Composite_dJoint_0"); the cross-check
# names them "#j" in both libraries, a composite's (an unnamed slide and a hinge) too.
UNNAMED = """<mujoco><worldbody><body name="a" pos="0 0 1"><freejoint/>
<inertial pos="0.02 0 0" mass="1" diaginertia="0.01 0.02 0.03"/>
<body name="b" pos="0.2 0 0"><joint name="n" axis="0 1 0"/>
<inertial pos="0.1 0 0" mass="0.5" diaginertia="0.001 0.002 0.003"/>
<body name="c" pos="0.2 0 0"><joint axis="1 0 0"/>
<inertial pos="0.1 0 0" mass="0.4" diaginertia="0.001 0.002 0.003"/>
<body name="d" pos="0.2 0 0"><joint type="slide" axis="1 0 0"/><joint name="m" axis="0 0 1"/>
<inertial pos="0 0.1 0" mass="0.3" diaginertia="0.001 0.002 0.003"/>
</body></body></body></body></worldbody></mujoco>
"""


def test_unnamed_joints_are_named_as_mujoco_names_them_and_pass(tmp_path) -> None:
    r = crosscheck.run(_write(tmp_path, UNNAMED), n=200)
    assert r.passed, r.verdict()
    assert r.joints == ("#0", "n", "#2", "#3", "m")
    with pytest.raises(
        ValidateError, match=r"joint 0 is an unnamed free joint; .*slides and hinges"
    ):
        mujoco_model.joints(mujoco_model.load(_write(tmp_path, UNNAMED))[0])  # the track's


def test_unnamed_joints_keep_the_parsers_names_when_the_named_ones_do_not_line_up(
    tmp_path,
) -> None:
    """MuJoCo's reading of another file: its joint 'k' is not Pinocchio's 'n'."""
    path = _write(tmp_path, UNNAMED.split("<body name=\"d\"")[0] + "</body></body></body>"
                  "</worldbody></mujoco>")  # fmt: skip
    other = _write(tmp_path, path.read_text().replace('name="n"', 'name="k"'), "o.xml")
    names = list(pinocchio_model.layout(
        pinocchio_model.load(path, fmt="mjcf", compiled=mujoco_model.load(other)[0])
    ))  # fmt: skip
    assert names == ["a_free", "n", "cJoint_0"]
    same = pinocchio_model.load(path, fmt="mjcf", compiled=mujoco_model.load(path)[0])
    assert list(pinocchio_model.layout(same)) == ["#0", "n", "#2"]
