"""`track --engine`: both engines behind the one interface (validate.engines.engine).

MuJoCo Warp runs `track` on its CPU device with float32's bounds, and names float32's
floor in the tracking rows; without the warp extra `--engine warp` is one line, exit 2.
"""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from validate import pipeline, track
from validate.__main__ import main
from validate.checks.check import CheckId
from validate.crosscheck import erd
from validate.engines import engine as engines
from validate.engines import mujoco_warp
from validate.engines.engine import MujocoC, Runs, States
from validate.task.scenario import default_model_path, load_named
from validate.task.track import Track

UR5 = "ur5_robot"
# A short UR5 task, so Warp's CPU device runs it in seconds: 20 steps of 10 ms (and the
# reruns' 40 and 80), a 2 cm move in 0.2 s, well inside the UR5's effort limits.
SHORT = Track(robot=UR5, duration=0.2, dt=0.01, move=(0.0, 0.0, 0.02))
SRC = Path(__file__).resolve().parents[1] / "src" / "validate"


def _check(r: track.TrackResults, name: str):  # type: ignore[no-untyped-def]
    return next(c for c in r.checks if c.name == name)


@dataclasses.dataclass(frozen=True)
class Counted(MujocoC):
    """MuJoCo C that counts what it is asked: a run goes through the interface or not."""

    calls: list[str] = dataclasses.field(default_factory=list)

    def _runs(self, r: Runs):  # type: ignore[no-untyped-def]
        self.calls.append(f"runs {len(r.ctrls)}")
        return super()._runs(r)

    def _inverse(self, model, states: States):  # type: ignore[no-untyped-def]
        self.calls.append("inverse")
        return super()._inverse(model, states)


def test_both_pipelines_simulate_and_invert_through_the_engine() -> None:
    counted = Counted()
    found = track.run(SHORT, urdf=erd.find(UR5), engine=counted)
    assert counted.calls == ["inverse", "runs 3"]
    plain = track.run(SHORT, urdf=erd.find(UR5))
    assert found.max_error_m == plain.max_error_m and found.settings.engine == "mujoco"
    counted.calls.clear()
    evidence = pipeline.gather(load_named("example3a"), model_path=default_model_path(),
                               engine=counted)  # fmt: skip
    assert counted.calls == ["inverse", "runs 3"] and evidence.engine is counted


def test_every_engine_reports_its_precision_and_round_off() -> None:
    c, w = engines.ENGINES["mujoco"], engines.ENGINES["warp"]
    assert (c.precision, c.float32, c.unit_roundoff) == ("float64", False, 2.0**-53)
    assert (w.precision, w.float32, w.unit_roundoff) == ("float32", True, 2.0**-24)
    assert tuple(engines.ENGINES) == engines.NAMES and engines.DEFAULT is c


def _compares_an_engine_name(node: ast.AST) -> bool:
    if not isinstance(node, ast.Compare):
        return False
    parts = [node.left, *node.comparators]
    return any(isinstance(p, ast.Constant) and p.value in engines.NAMES for p in parts)


def test_no_engine_is_chosen_by_its_name_outside_the_engines() -> None:
    """The pipelines, checks and app ask the engine what it is (its precision); only
    validate.engines maps a name to an engine. (The pages, validate.render, still read
    the name a results file records.)"""
    found = [
        f"{path.relative_to(SRC)}:{node.lineno}"
        for path in SRC.rglob("*.py")
        if path.relative_to(SRC).parts[0] not in ("engines", "render")
        for node in ast.walk(ast.parse(path.read_text("utf-8")))
        if _compares_an_engine_name(node)
    ]
    assert found == []


def test_track_on_warp_is_refused_in_one_line_without_the_extra(
    monkeypatch, tmp_path, capsys
) -> None:
    monkeypatch.setattr(mujoco_warp, "available", lambda: False)
    code = main(["track", "--erd", UR5, "--engine", "warp", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "pip install '.[warp]'" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_track_all_takes_no_other_engine(tmp_path, capsys) -> None:
    code = main(["track", "all", "--engine", "warp", "--out", str(tmp_path)])
    assert code == 2 and "--engine warp takes one robot" in capsys.readouterr().err


@pytest.mark.warp
@pytest.mark.skipif(not mujoco_warp.available(), reason=f"needs {mujoco_warp.INSTALL}")
def test_track_on_warp_runs_on_its_cpu_device_with_float32_bounds(tmp_path) -> None:
    code = main(["track", "--erd", UR5, "--engine", "warp", "--duration", "0.2", "--dt", "0.01",
                 "--move", "0", "0", "0.02", "--out", str(tmp_path), "--no-report"])  # fmt: skip
    assert code in (0, 1) and (tmp_path / f"track-{UR5}.json").is_file()
    found = track.run(SHORT, urdf=erd.find(UR5), engine=engines.get("warp"))
    s = found.settings
    assert (s.engine, s.precision, s.device) == ("warp", "float32", "cpu")
    c_run = track.run(SHORT, urdf=erd.find(UR5))
    # Warp's mjw.inverse is float32: its gap to RNEA is far above float64's bound, within
    # float32's (2^-24 of the torques, with float64's operation count and margin).
    mj, c_mj = (_check(r, CheckId.TRACK_TORQUE_MJ_INVERSE) for r in (found, c_run))
    assert mj.passed and mj.value > c_mj.tolerance and "2^-24" in mj.reason
    assert "mjw.inverse" in mj.meaning
    # The tracking rows name float32's floor of this task, fixed before the run.
    x = max(found.settings.reach, 0.02)
    floor = math.sqrt(20) * 2.0**-24 * x
    for name in (CheckId.TRACKING, CheckId.TRACKING_ORIENTATION):
        assert f"round-off floor on this task is about sqrt(N) u X = {floor:.2g} m" in (
            _check(found, name).detail
        )
    assert "float32" not in _check(c_run, CheckId.TRACKING).detail
    # Warp's error differs from MuJoCo C's by float32's round-off, not by the physics.
    assert abs(found.max_error_m - c_run.max_error_m) < 10 * floor
    assert np.all(np.isfinite(found.series.error))


def test_the_bounds_follow_the_precision_the_engine_reports() -> None:
    from validate.checks import precision, tolerances, tolerances_float32

    c, w = engines.ENGINES["mujoco"], engines.ENGINES["warp"]
    assert precision.torque_tolerance(c, 30.0) == tolerances.torque_tolerance(30.0)
    assert precision.torque_tolerance(w, 30.0) == tolerances_float32.float32_torque_tolerance(30.0)
    assert precision.state_floor(c, 1.5, 4000) == tolerances.roundoff_floor(1.5, 4000)
    assert precision.state_floor(w, 1.5, 4000) == pytest.approx(math.sqrt(4000) * 2.0**-24 * 1.5)


def test_robot_and_erd_together_are_refused(tmp_path, capsys) -> None:
    code = main(["track", UR5, "--erd", UR5, "--out", str(tmp_path)])
    assert code == 2 and "not both" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
