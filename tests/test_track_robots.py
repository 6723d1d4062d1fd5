"""`track` on the robots example-robot-data ships, judged by what they do: the URDF's joint
damping is in the torques and the energy balance, a free-space move switches off what a
planner's collision model and dry friction would add, a damping too stiff for rk4 is
refused before the run, a 2-joint arm moves in its plane, and a frame no joint can move
or a robot without mass is refused with its reason.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate import track
from validate.__main__ import main
from validate.checks.check import CheckId
from validate.crosscheck import erd
from validate.engines import mujoco_robot, pinocchio_robot
from validate.errors import ValidateError
from validate.robot import feasibility, ik
from validate.task.track import Track

DAMPED_PLANAR = "double_pendulum_simple"  # 2 joints, damping 0.05 N*m*s/rad, 3 collision geoms


def _check(r: track.TrackResults, name: str):
    return next(c for c in r.checks if c.name == name)


@pytest.fixture(scope="module")
def damped() -> track.TrackResults:
    return track.run(Track(robot=DAMPED_PLANAR), urdf=erd.find(DAMPED_PLANAR))


def test_a_damped_arm_passes_with_the_damping_in_its_torques(damped: track.TrackResults) -> None:
    robot = pinocchio_robot.load(erd.find(DAMPED_PLANAR), None)
    assert np.all(pinocchio_robot.damping(robot) > 0)
    assert damped.passed, [c.name for c in damped.checks if not c.passed]
    for name in (CheckId.TRACK_TORQUE_MJ_INVERSE, CheckId.ENERGY_MUJOCO, CheckId.ENERGY_ORDER):
        assert _check(damped, name).passed
    assert damped.settings.equations == "plane"
    assert any("contacts of its 3 collision geoms" in n for n in damped.notes)


def test_without_the_damping_term_the_same_run_fails(monkeypatch) -> None:
    """The negative twin: RNEA alone is not the damped arm's inverse dynamics."""
    monkeypatch.setattr(pinocchio_robot, "damping", lambda robot: np.zeros(robot.nv))
    r = track.run(Track(robot=DAMPED_PLANAR), urdf=erd.find(DAMPED_PLANAR))
    assert not _check(r, CheckId.TRACK_TORQUE_MJ_INVERSE).passed
    assert not _check(r, CheckId.TRACKING_VANISHES).passed


def _damped_slide(mass: float, damping: float) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(
        f"""<mujoco><option gravity="0 0 0"/><worldbody><body>
        <joint name="x" type="slide" axis="1 0 0" damping="{damping}"/>
        <geom type="sphere" size="0.1" mass="{mass}" contype="0" conaffinity="0"/>
        </body></worldbody><actuator><motor joint="x"/></actuator></mujoco>"""
    )


def test_dissipated_energy_is_fourth_order_on_the_exact_decay() -> None:
    """On x' = v0 exp(-c t) (c = d/m, no force) the damper takes 1/2 m v0^2 (1 - exp(-2 c t));
    the corrected trapezoid's error falls 16-fold a halving (O(h^4), RK4's own order)."""
    m, d, v0, duration = 2.0, 3.0, 1.5, 1.0
    model = _damped_slide(m, d)
    c = d / m
    errors = []
    for n in (50, 100, 200):
        t = np.linspace(0.0, duration, n + 1)
        qvel = (v0 * np.exp(-c * t))[:, None]
        qpos = (v0 / c * (1.0 - np.exp(-c * t)))[:, None]
        lost = mujoco_robot.dissipated(model, qpos, qvel, np.zeros((n, 1)), dt=duration / n)
        exact = 0.5 * m * v0**2 * (1.0 - np.exp(-2.0 * c * t))
        errors.append(np.abs(lost - exact).max())
    assert errors[0] < 1e-6
    observed = np.log2(errors[0] / errors[1]), np.log2(errors[1] / errors[2])
    assert all(abs(o - 4.0) < 0.1 for o in observed), observed


def test_damping_rate_is_d_over_m_and_a_stiff_one_is_refused_for_rk4() -> None:
    model = _damped_slide(2.0, 3000.0)
    rate = mujoco_robot.damping_rate(model, np.zeros((3, 1)))
    assert np.allclose(rate, 1500.0, rtol=1e-12)  # d / m
    t = np.array([0.0, 0.5, 1.0])
    with pytest.raises(ValidateError, match=r"stable only for dt <= 0.0019 s.*--dt 0.001\b"):
        feasibility.stable_step(rate, t, dt=0.002, integrator="rk4", times=(1.0, 0.5))
    feasibility.stable_step(rate, t, dt=0.001, integrator="rk4", times=(1.0, 0.5))
    feasibility.stable_step(rate, t, dt=0.002, integrator="implicitfast", times=(1.0, 0.5))
    assert abs(feasibility.RK4_REAL_LIMIT - 2.785293563405282) < 1e-12


def test_the_urdf_as_model_keeps_its_contacts_and_fails_naming_them() -> None:
    urdf = erd.find(DAMPED_PLANAR)
    r = track.run(Track(robot=DAMPED_PLANAR, model=str(urdf)), urdf=urdf)
    row = _check(r, CheckId.TRACK_TORQUE_MJ_INVERSE)
    assert not row.passed and "contacts" in row.detail


def test_a_planar_arm_moves_in_its_plane() -> None:
    r = track.run(Track(robot="TwoDofs"), urdf=erd.find("TwoDofs"))  # a horizontal plane
    assert r.passed, [c.name for c in r.checks if not c.passed]
    move = np.array(r.settings.move)
    assert abs(move[2]) < 1e-12 and np.linalg.norm(move) > 0.0  # +z is normal: +x instead


def test_planned_move_projects_on_the_plane_and_refuses_leaving_it() -> None:
    tilt = 1e-6
    plane = np.array([[1.0, 0.0, 0.0], [0.0, np.sin(tilt), np.cos(tilt)]])
    red = ik.Redundancy("plane", ("a", "b"), (), plane)
    moved = ik.planned_move(red, (0.0, 0.0, 0.1), 0.1)
    assert np.allclose(plane.T @ (plane @ moved), moved, atol=1e-18)
    assert abs(np.linalg.norm(moved) - 0.1) < 1e-12
    with pytest.raises(ValidateError, match="leaves the plane"):
        ik.planned_move(red, (0.0, 0.1, 0.0), 0.1)
    flat = ik.Redundancy("plane", ("a", "b"), (), np.eye(3)[:2])
    assert np.allclose(ik.planned_move(flat, None, 0.2), (0.2, 0.0, 0.0))


def test_a_frame_on_its_last_joints_axis_is_refused(tmp_path: Path, capsys) -> None:
    assert main(["track", "double_pendulum", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "lies on the axis of joint 'joint2'" in err and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_a_robot_without_mass_is_refused(tmp_path: Path) -> None:
    links = "".join(f'<link name="l{k}"/>' for k in range(3))
    joints = "".join(
        f'<joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{k + 1}"/>'
        f'<origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>'
        f'<limit lower="-3" upper="3" effort="10" velocity="10"/></joint>'
        for k in range(2)
    )
    urdf = tmp_path / "ghost.urdf"
    urdf.write_text(f'<robot name="ghost">{links}{joints}</robot>')
    with pytest.raises(ValidateError, match="massless"):
        track.run(Track(robot=str(urdf), q0=(0.3, 0.4)), urdf=urdf)


def test_default_frames_are_the_hands_tool_and_names_prefer_links() -> None:
    assert pinocchio_robot.load(erd.find("kinova"), None).frame == "j2s6s200_end_effector"
    assert pinocchio_robot.load(erd.find("ur5_robot"), None).frame == "tool0"
    robot = pinocchio_robot.load(erd.find("so100"), "gripper")  # a link and its joint
    frame = robot.model.frames[robot.frame_id]
    assert frame.name == "gripper" and frame.type == pinocchio_robot.pin.FrameType.BODY


def test_track_all_passes_eight_arms_and_says_why_of_every_other() -> None:
    """Issue 20's sweep: at least 8 arms PASS with their default task; a FAIL names its
    failing check, a refusal its reason and what to change."""
    from validate import track_sweep

    found = track_sweep.sweep()
    counts = found.counts
    assert counts["PASS"] >= 8, [(r.robot, r.verdict) for r in found.rows]
    for row in found.rows:
        if row.verdict == "FAIL":
            assert any(row.detail.startswith(f"{c}: ") for c in CheckId), row
        elif row.verdict == "REFUSED":
            assert row.detail and ":" in row.detail, row


def test_a_urdf_pinocchio_cannot_read_is_one_refusal_and_no_native_noise(
    tmp_path: Path, capfd
) -> None:
    """urdfdom writes its parse errors to fd 2 too; the refusal alone says them."""
    from validate.engines import pinocchio_model

    urdf = tmp_path / "nameless.urdf"
    urdf.write_text('<robot><link name="a"/></robot>')
    with pytest.raises(ValidateError, match="Pinocchio cannot read"):
        pinocchio_model.load(urdf, fmt="urdf")
    assert capfd.readouterr().err == ""


def test_summary_prints_the_title_and_verdict_and_the_header_says_the_engine(
    tmp_path: Path, capsys
) -> None:
    assert main(["track", "TwoDofs", "--out", str(tmp_path)]) == 0
    full = capsys.readouterr().out
    assert "by MuJoCo C" in full and "orientation as the joints give it" in full
    assert main(["track", "TwoDofs", "--summary", "--out", str(tmp_path / "s")]) == 0
    short = capsys.readouterr().out.splitlines()
    assert short[0].startswith("track TwoDofs: frame Tip") and "PASS: all" in short[2]
    assert not any("check " in line for line in short)  # no rows: none failed


def test_a_failing_order_of_a_stiffly_damped_arm_names_the_damping() -> None:
    """talos_left_arm's damping decays at ~900 1/s: at dt = 1 ms (dt x rate = 0.9) rk4's
    energy order reads 4.24, and the row says why and which dt brings it in."""
    from validate.checks import robot_checks
    from validate.checks.check import Tolerance, make_check
    from validate.task.line import CartesianLine
    from validate.task.track import BANG_BANG

    order = make_check(CheckId.ENERGY_ORDER, 0.239, Tolerance(0.15, "order", "r"),
                       meaning="m", detail="d")  # fmt: skip
    task = Track(robot="x")
    line = CartesianLine(np.zeros(3), np.array([0.0, 0.0, 0.1]), 1.0, BANG_BANG)
    (named,) = robot_checks.damping_cause([order], 923.0, task, line)
    assert "923 1/s" in named.cause and named.rerun == "--dt 0.0005"
    assert robot_checks.damping_cause([order], 400.0, task, line) == [order]  # 0.4: in range
    euler = Track(robot="x", integrator="euler")
    assert robot_checks.damping_cause([order], 923.0, euler, line) == [order]
