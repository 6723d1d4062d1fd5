"""`track`: a real arm's frame along a straight line, open loop on RNEA's torques.

UR5 is the issue's acceptance case: it passes at the default dt with second order; the
same task on an MJCF whose forearm is 1 % heavier fails, naming the body, with an error
that does not vanish as dt -> 0. Bad tasks are refused with one line (exit 2).
"""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

from validate import track
from validate.__main__ import main
from validate.checks.check import CheckId
from validate.crosscheck import erd, meshes
from validate.engines import mujoco_model, pinocchio_robot
from validate.errors import ValidateError
from validate.robot import ik
from validate.task import track as task_file
from validate.task.line import CartesianLine
from validate.task.track import Track

UR5 = "ur5_robot"


@pytest.fixture(scope="module")
def ur5() -> track.TrackResults:
    return track.run(Track(robot=UR5), urdf=erd.find(UR5))


def _check(r: track.TrackResults, name: str):
    return next(c for c in r.checks if c.name == name)


def test_ur5_passes_at_the_default_dt_with_second_order(ur5: track.TrackResults) -> None:
    assert ur5.passed, [c.name for c in ur5.checks if not c.passed]
    assert ur5.max_error_m <= 1e-6
    assert abs(ur5.refinement.observed_order - 2.0) <= 0.15
    assert ur5.settings.equations == "pose" and len(ur5.settings.active) == 6


def test_torques_three_ways_agree_to_round_off(ur5: track.TrackResults) -> None:
    for name in (CheckId.TRACK_TORQUE_CRBA, CheckId.TRACK_TORQUE_MJ_INVERSE):
        c = _check(ur5, name)
        assert c.passed and c.value < 1e-12


def test_ik_is_exact_and_its_rates_are_derivatives_of_its_angles() -> None:
    """q' and q'' from the Jacobian match central differences of q (fixed step, named
    tolerance: the difference's O(h^2) truncation at h = 1e-4 s on rates of ~1 rad/s)."""
    robot = pinocchio_robot.load(erd.find(UR5), "tool0")
    theta0 = np.array(task_file.STARTS[UR5][1])
    p0, _ = pinocchio_robot.pose(robot, robot.model.createData(), theta0)
    line = CartesianLine(p0, np.array([0.0, 0.0, 0.2]), 1.0, task_file.BANG_BANG)
    red = ik.resolve(robot, theta0)
    h, t = 1e-4, np.array([0.2, 0.7])
    m = ik.solve(robot, line, red, theta0, np.concatenate([t - h, t, t + h]), reach=1.0)
    theta = m.theta.reshape(3, 2, -1)
    rate = (theta[2] - theta[0]) / (2 * h)
    acc = (theta[2] - 2 * theta[1] + theta[0]) / h**2
    finite_difference_tol = 1e-6  # rad/s; h^2 times the third derivative's ~100 rad/s^3
    assert np.abs(rate - m.omega.reshape(3, 2, -1)[1]).max() < finite_difference_tol
    assert np.abs(acc - m.alpha.reshape(3, 2, -1)[1]).max() < 1e-3  # h^2 * q'''' ~ 1e-3
    data = robot.model.createData()
    for k, tk in enumerate(t):
        p, _ = pinocchio_robot.pose(robot, data, theta[1, k])
        assert np.linalg.norm(p - line.sample(tk).p[0]) < 1e-14


def _ur5_mjcf(tmp_path: Path, *, forearm_scale: float) -> Path:
    urdf = erd.find(UR5)
    stripped = meshes.without_unreadable_meshes(urdf)
    assert stripped is not None
    text = mujoco_model.resolve_packages(stripped[0], erd.package_dirs())
    xml = mujoco.MjSpec.from_string(text).to_xml()
    heavier = re.sub(
        r'(<body name="forearm_link"[^\n]*\n\s*<inertial[^>]*mass=")([0-9.e-]+)',
        lambda m: m[1] + repr(float(m[2]) * forearm_scale),
        xml,
    )
    assert heavier != xml or forearm_scale == 1.0
    path = tmp_path / "ur5.xml"
    path.write_text(heavier)
    return path


def test_a_heavier_forearm_fails_naming_the_body_and_does_not_vanish(tmp_path: Path) -> None:
    model = _ur5_mjcf(tmp_path, forearm_scale=1.01)
    r = track.run(Track(robot=UR5, model=str(model)), urdf=erd.find(UR5))
    assert not r.passed
    assert "forearm_link" in r.parity_verdict
    kinematics = _check(r, CheckId.CROSSCHECK_KINEMATICS)
    assert not kinematics.passed and "forearm_link" in kinematics.detail
    tracking = _check(r, CheckId.TRACKING)
    assert not tracking.passed
    assert "does not vanish" in tracking.detail and "--dt" not in tracking.detail  # no dt cures it
    assert not _check(r, CheckId.TRACKING_VANISHES).passed
    assert r.refinement.extrapolated > 0.5 * r.refinement.errors[0]


def test_an_mjcf_written_to_six_digits_passes_its_drift_named(tmp_path: Path) -> None:
    """MjSpec.to_xml writes 6 significant digits (diaginertia 0.0494433 for the URDF's
    0.049443313556): the parity finds the files alike within written precision, and what
    stays of the tracking error and of Pinocchio's energy residual as dt -> 0 is their
    difference, computed from both files (the heavier forearm above gets no such share)."""
    model = _ur5_mjcf(tmp_path, forearm_scale=1.0)
    r = track.run(Track(robot=UR5, model=str(model)), urdf=erd.find(UR5))
    assert r.passed, [(c.name, c.value, c.tolerance) for c in r.checks if not c.passed]
    vanishes = _check(r, CheckId.TRACKING_VANISHES)
    assert vanishes.value > 0.1 * r.refinement.errors[0]  # more than the integrator's share
    assert "two files' difference" in vanishes.detail
    assert "two files' difference" in _check(r, CheckId.ENERGY_VANISHES).detail


def test_cli_writes_json_and_page_and_exits_0(tmp_path: Path, capsys) -> None:
    assert main(["track", UR5, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "PASS: all" in out
    page = (tmp_path / "track-ur5_robot.html").read_text()
    assert "fig-track-error" in page and 'id="verdict-word">PASS' in page
    assert (tmp_path / "track-ur5_robot.json").is_file()


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--q0", "0", "1"], "q0 has 2 values"),
        (["--frame", "no_such_frame"], "no frame named 'no_such_frame'"),
        (["--dt", "0.0003"], "does not divide"),
        (["--move", "0", "0", "0"], "move is zero"),
        (["--q0", "0", "-1.2", "1.5", "-1.9", "-1.57", "99"], "outside its limits"),
        (["--move", "0", "0", "5"], "does not converge"),
    ],
)
def test_bad_tasks_are_refused_with_one_line(
    tmp_path: Path,
    capsys,
    args: list[str],
    said: str,
) -> None:
    assert main(["track", UR5, "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    assert said in err and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_task_toml_is_validated(tmp_path: Path) -> None:
    good = 'robot = "ur5_robot"\nmove = [0, 0, 0.1]\n[simulation]\ndt = 0.002\n'
    task = task_file.parse(good, source="t.toml", folder=tmp_path)
    assert task.move == (0.0, 0.0, 0.1) and task.dt == 0.002
    with pytest.raises(ValidateError, match="unknown key mvoe"):
        task_file.parse('robot = "ur5_robot"\nmvoe = [0, 0, 0.1]\n', source="t", folder=tmp_path)
    with pytest.raises(ValidateError, match="move must be a list of 3 numbers"):
        task_file.parse('robot = "ur5_robot"\nmove = [0, 0]\n', source="t", folder=tmp_path)


def test_the_sweeps_json_carries_its_provenance() -> None:
    from validate import provenance, track_sweep
    from validate.results import jsonable

    env = provenance.environment(erd.find(UR5))
    row = track_sweep.TrackRow(UR5, "PASS", 4e-7, 2.0, "frame tool0")
    doc = jsonable(track_sweep.TrackSweep((row,), ("go1",), env))
    assert doc["environment"]["model_sha256"] == env.model_sha256
    assert doc["rows"][0]["verdict"] == "PASS" and doc["passed"] is True


def test_the_deviation_is_the_error_in_the_lines_axes(ur5: track.TrackResults) -> None:
    from validate.task.line import line_frame

    s = ur5.series
    axes = line_frame(np.array(ur5.settings.move) / np.linalg.norm(ur5.settings.move))
    assert np.allclose(axes @ axes.T, np.eye(3), atol=1e-15)  # orthonormal
    assert np.allclose(np.linalg.norm(s.deviation, axis=1), s.error, rtol=1e-12, atol=1e-20)
    assert np.allclose(axes[0], (0.0, 0.0, 1.0))  # UR5's move is +z: along is z
