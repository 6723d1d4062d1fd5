"""The shipped scenarios: `list` shows them, `run` passes each on its generated model, and
the tracking bound each declares is the error constant measured on it."""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
from pathlib import Path

import pytest

from validate.__main__ import main
from validate.checks import tolerances
from validate.checks.check import CheckId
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
    """`run NAME` for every shipped scenario, once, in-process (tests/test_example3a.py runs
    the CLI as a process): exit code, JSON, printed text, folder."""
    found = {}
    for name in SHIPPED:
        out = tmp_path_factory.mktemp(name)
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
            code = main(["run", name, "--out", str(out)])
        doc = json.loads((out / f"{name}.json").read_text("utf-8"))
        found[name] = (code, doc, printed.getvalue(), out)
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
def test_shipped_scenarios_meet_the_default_acceptance(runs, name, assert_close) -> None:
    """No scenario declares a tracking tolerance: each meets 1e-6 m per metre of its path
    at its shipped dt, and its error is the integrator's (second order, vanishing)."""
    sc = scenario.load_named(name)
    _, doc, _, _ = runs[name]
    by_name = {c["name"]: c for c in doc["checks"]}
    c = by_name[CheckId.TRACKING]
    assert sc.tracking_tolerance is None
    bound = tolerances.tracking_tolerance(None, sc.length)
    assert (c["tolerance"], c["reason"]) == (bound.value, bound.reason)
    assert_close(bound.value, 1e-6 * sc.length, atol=0, rtol=1e-15, msg="1e-6 m per metre")
    assert c["passed"], c["detail"]
    assert (
        by_name[CheckId.TRACKING_ORDER]["passed"] and by_name[CheckId.TRACKING_VANISHES]["passed"]
    )


def test_the_book_beyond_90_degrees_is_a_warning_in_the_output(runs) -> None:
    code, doc, printed, _ = runs["long-diagonal"]
    assert code == 0
    assert len(doc["warnings"]) == 1 and "134.23 deg" in doc["warnings"][0]
    assert "warning: theta2 reaches 134.23 deg" in printed
    assert runs["example3a"][1]["warnings"] == []


def test_run_takes_a_toml_file_and_a_given_model(tmp_path, capsys, model_path) -> None:
    source = scenario.resources.files("validate.task") / "scenarios" / "horizontal.toml"
    mine = tmp_path / "my-task.toml"
    mine.write_text(source.read_text("utf-8").replace('name = "horizontal"', 'name = "mine"'))
    args = ["run", str(mine), "--model", str(model_path), "--out", str(tmp_path), "--no-report"]
    assert main(args) == 0
    assert not (tmp_path / "mine.xml").exists()  # given a model, nothing is generated
    doc = json.loads((tmp_path / "mine.json").read_text())
    assert doc["environment"]["model_path"] == str(model_path)


def test_a_model_of_another_arm_fails_the_audit(tmp_path, capsys, model_path) -> None:
    """quintic-light declares l1 = 0.8 m, l2 = 0.6 m; the shipped model has 1 m links. They
    reach all of its path (2 m, no inner hole), so the run is not refused: it fails."""
    code = main(["run", "quintic-light", "--model", str(model_path), "--out", str(tmp_path)])
    captured = capsys.readouterr()
    assert code == 1, captured.err
    assert CheckId.ARM_PARAMETERS in captured.out.split("FAIL: ")[-1]


def test_euler_fails_tracking_on_a_smooth_profile(tmp_path, capsys) -> None:
    args = ["run", "quintic-light", "--integrator", "euler", "--out", str(tmp_path), "--no-report"]
    assert main(args) == 1
    assert CheckId.TRACKING in capsys.readouterr().out.split("FAIL: ")[-1]
