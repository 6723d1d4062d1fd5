"""The shipped scenarios: `list` shows them, `run` passes each on its generated model, and
the tracking bound each declares is the error constant measured on it."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import MODEL, assert_close

from validate.__main__ import main
from validate.checks import tolerances
from validate.task import scenario

SHIPPED = scenario.known_scenarios()
pytestmark = pytest.mark.slow


def test_list_shows_every_shipped_scenario_with_its_title(capsys) -> None:
    assert main(["list"]) == 0
    printed = capsys.readouterr().out
    assert {"example3a", "horizontal", "long-diagonal", "quintic-light"} <= set(SHIPPED)
    for name in SHIPPED:
        sc = scenario.load_named(name)
        line = next(x for x in printed.splitlines() if x.split()[0] == name)
        assert sc.title in line and sc.profile in line


def test_shipped_scenarios_cover_every_profile_and_both_elbows() -> None:
    loaded = [scenario.load_named(n) for n in SHIPPED]
    assert {s.profile for s in loaded} == set(scenario.PROFILES)
    assert {s.elbow for s in loaded} == {"pos", "neg"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple[int, dict, str, Path]]:
    """`run NAME` for every shipped scenario, once: exit code, JSON, printed text, folder."""
    found = {}
    for name in SHIPPED:
        out = tmp_path_factory.mktemp(name)
        proc = subprocess.run(
            [sys.executable, "-m", "validate", "run", name, "--out", str(out)],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        doc = json.loads((out / f"{name}.json").read_text("utf-8"))
        found[name] = (proc.returncode, doc, proc.stdout + proc.stderr, out)
    return found


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_passes_on_its_generated_model(runs, name) -> None:
    code, doc, printed, out = runs[name]
    failed = [(c["name"], c["value"], c["detail"]) for c in doc["checks"] if not c["passed"]]
    assert code == 0 and doc["passed"], failed
    assert "PASS: all" in printed
    model = out / f"{name}.xml"
    assert doc["environment"]["model_path"] == str(model)
    assert doc["environment"]["model_sha256"] == hashlib.sha256(model.read_bytes()).hexdigest()
    assert doc["settings"]["profile"] == scenario.load_named(name).profile


@pytest.mark.parametrize("name", SHIPPED)
def test_declared_tracking_constant_is_the_measured_one(runs, name) -> None:
    """The bound is 2 C dt^2 with the C the TOML declares; the run must measure that C
    (rounded up by less than 1 %), so the constant can be neither stale nor inflated."""
    sc = scenario.load_named(name)
    _, doc, _, _ = runs[name]
    c = next(c for c in doc["checks"] if c["name"] == "tracking: max end-effector error")
    constant = sc.tracking_error_constant
    assert constant is not None
    bound = tolerances.tracking_tolerance(constant, sc.dt, scenario=name)
    assert (c["tolerance"], c["reason"]) == (bound.value, bound.reason)
    assert_close(bound.value, 2 * constant * sc.dt**2, atol=0, rtol=1e-15, msg="2 C dt^2")
    assert 0.99 * constant <= c["value"] / sc.dt**2 <= constant


def test_the_book_beyond_90_degrees_is_a_warning_in_the_output(runs) -> None:
    code, doc, printed, _ = runs["long-diagonal"]
    assert code == 0
    assert len(doc["warnings"]) == 1 and "134.23 deg" in doc["warnings"][0]
    assert "warning: theta2 reaches 134.23 deg" in printed
    assert runs["example3a"][1]["warnings"] == []


def test_run_takes_a_toml_file_and_a_given_model(tmp_path, capsys) -> None:
    source = scenario.resources.files("validate.task") / "scenarios" / "horizontal.toml"
    mine = tmp_path / "my-task.toml"
    mine.write_text(source.read_text("utf-8").replace('name = "horizontal"', 'name = "mine"'))
    assert main(["run", str(mine), "--model", str(MODEL), "--out", str(tmp_path)]) == 0
    assert not (tmp_path / "mine.xml").exists()  # given a model, nothing is generated
    doc = json.loads((tmp_path / "mine.json").read_text())
    assert doc["environment"]["model_path"] == str(MODEL)


def test_a_model_of_another_arm_fails_the_audit(tmp_path, capsys) -> None:
    """quintic-light declares l1 = 0.8 m, l2 = 0.6 m; the shipped model has 1 m links."""
    code = main(["run", "quintic-light", "--model", str(MODEL), "--out", str(tmp_path)])
    assert code in (1, 2)
    captured = capsys.readouterr()
    if code == 1:
        assert "model audit: arm parameters" in captured.out.split("FAIL: ")[-1]
    else:  # the model's longer links can also put the path off its workspace
        assert captured.err.startswith("error: ")


def test_euler_fails_tracking_on_a_smooth_profile(tmp_path, capsys) -> None:
    assert main(["run", "quintic-light", "--integrator", "euler", "--out", str(tmp_path)]) == 1
    assert "tracking: max end-effector error" in capsys.readouterr().out.split("FAIL: ")[-1]


@pytest.mark.parametrize(
    ("replace", "message"),
    [
        (("end = [-0.6, 1.45]", "end = [-1.6, 1.45]"), "is outside the workspace"),
        (("accel_time = 0.4", "accel_time = 0.8"), "shorter than half the duration"),
        (("dt = 0.001", "dt = 0.003"), "does not divide"),
    ],
    ids=["reach", "ramp", "dt"],
)
def test_bad_task_exits_2_before_writing_anything(tmp_path, replace, message) -> None:
    source = scenario.resources.files("validate.task") / "scenarios" / "horizontal.toml"
    bad = tmp_path / "bad.toml"
    text = source.read_text("utf-8")
    assert replace[0] in text
    bad.write_text(text.replace(*replace))
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "validate", "run", str(bad), "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr and proc.stderr.count("\n") == 1
    assert "Traceback" not in proc.stderr
    assert not out.exists() or not any(out.iterdir())


def test_unknown_scenario_name_lists_the_shipped_ones(capsys) -> None:
    assert main(["run", "nope"]) == 2
    assert "known scenarios: example3a, horizontal" in capsys.readouterr().err
