"""`python -m validate compare A.json B.json`: what changed between two results files.

The runs come from the session's fixtures (conftest.py) where one exists; edited copies of
their JSON make the moves and the refusals.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
from pathlib import Path
from typing import Any

import pytest
from conftest import CliRun

from validate.__main__ import main
from validate.checks.check import CheckId
from validate.compare import bounds, load


def _compare(*args: str | Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["compare", *map(str, args)])
    return code, out.getvalue(), err.getvalue()


def _write(path: Path, doc: dict[str, Any]) -> Path:
    path.write_text(json.dumps(doc), "utf-8")
    return path


@pytest.fixture(scope="module")
def run_json(example3a_cli: CliRun) -> Path:
    return example3a_cli.folder / "example3a.json"


@pytest.fixture(scope="module")
def euler_json(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("euler")
    with contextlib.redirect_stdout(io.StringIO()):
        main(["example3a", "--integrator", "euler", "--out", str(folder), "--no-report"])
    return folder / "example3a.json"


def test_identical_runs_are_the_same(run_json: Path) -> None:
    code, out, err = _compare(run_json, run_json)
    assert (code, err) == (0, "")
    assert out.splitlines()[-1].startswith("SAME:")


def test_euler_against_rk4_names_the_tracking_check(run_json: Path, euler_json: Path) -> None:
    code, out, _ = _compare(run_json, euler_json)
    assert code == 1
    row = next(line for line in out.splitlines() if line.strip().startswith(CheckId.TRACKING))
    assert "VERDICT CHANGED" in row
    assert CheckId.TRACKING in out.splitlines()[-1]
    assert "integrator" in out  # the setting that differs, side by side


def test_run_against_convergence_is_refused_in_one_line(
    run_json: Path, tmp_path: Path, example3a_cli: CliRun
) -> None:
    doc = example3a_cli.doc()
    study = {"command": "convergence", "passed": True, "checks": [],
             "settings": doc["settings"], "convergence": doc["convergence"],
             "environment": doc["environment"]}  # fmt: skip
    code, out, err = _compare(run_json, _write(tmp_path / "convergence.json", study))
    assert (code, out) == (2, "")
    assert err.startswith("error: ") and err.count("\n") == 1 and "convergence" in err


def test_another_scenario_is_refused(run_json: Path, tmp_path: Path, example3a_cli: CliRun) -> None:
    doc = example3a_cli.doc()
    doc["settings"]["scenario"] = "horizontal"
    code, _, err = _compare(run_json, _write(tmp_path / "horizontal.json", doc))
    assert code == 2 and "different scenarios" in err and err.count("\n") == 1


def test_an_older_file_without_command_is_told_by_its_keys(
    run_json: Path, tmp_path: Path, example3a_cli: CliRun
) -> None:
    doc = example3a_cli.doc()
    del doc["command"]
    code, _, err = _compare(run_json, _write(tmp_path / "old.json", doc))
    assert (code, err) == (0, "")


def _moved(doc: dict[str, Any], factor: float) -> dict[str, Any]:
    """A copy with tracking.max_error_m moved by `factor` times its bound in that file."""
    bound = next(n.bound.value for n in bounds.numbers(doc, load_command(doc))
                 if n.name == "tracking.max_error_m")  # fmt: skip
    moved = copy.deepcopy(doc)
    moved["tracking"]["max_error_m"] += factor * bound
    return moved


def load_command(doc: dict[str, Any]) -> Any:
    from validate.compare.files import command_of

    return command_of(doc, Path("doc.json"))


@pytest.mark.parametrize(("factor", "code"), [(0.5, 0), (2.0, 1)])
def test_a_number_is_reported_only_beyond_its_bound(
    run_json: Path, tmp_path: Path, example3a_cli: CliRun, factor: float, code: int
) -> None:
    moved = _write(tmp_path / "moved.json", _moved(example3a_cli.doc(), factor))
    got, out, _ = _compare(run_json, moved)
    assert got == code
    assert ("tracking.max_error_m" in out.splitlines()[-1]) == (code == 1)


def _sweep(robots: dict[str, float]) -> dict[str, Any]:
    rows = [{"robot": r, "path": f"/x/{r}.urdf", "verdict": "PASS", "dof": 2,
             "largest_gap": gap, "explained_by": [], "remaining": 1e-14, "where": "",
             "reason": "", "seconds": 0.1, "sha256": "0" * 64}
            for r, gap in robots.items()]  # fmt: skip
    return {"command": "crosscheck-sweep", "n_states": 1000, "seed": 0, "passed": True,
            "rows": rows, "checks": [], "environment": {}}  # fmt: skip


def test_a_robot_missing_from_a_sweep_is_a_difference(tmp_path: Path) -> None:
    a = _write(tmp_path / "a.json", _sweep({"ur5": 1.0, "panda": 2.0}))
    b = _write(tmp_path / "b.json", _sweep({"ur5": 1.0}))
    code, out, _ = _compare(a, b)
    assert code == 1
    assert "panda" in out.splitlines()[-1] and "MISSING" in out
    assert _compare(a, a)[0] == 0


def test_a_sweep_row_moved_beyond_the_crosscheck_bound(tmp_path: Path) -> None:
    a = _write(tmp_path / "a.json", _sweep({"ur5": 1.0}))
    within = _write(tmp_path / "b.json", _sweep({"ur5": 1.0 + 1e-12}))
    beyond = _write(tmp_path / "c.json", _sweep({"ur5": 1.001}))
    assert _compare(a, within)[0] == 0
    assert _compare(a, beyond)[0] == 1


@pytest.mark.parametrize(
    ("name", "text"),
    [("missing.json", None), ("bad.json", "{not json"), ("list.json", "[1, 2]"),
     ("foreign.json", '{"passed": true}'), ("cut.json", '{"command": "run", "passed": true, '
                                           '"checks": [], "settings": {"scenario": "x"}}')],
)  # fmt: skip
def test_a_bad_file_is_one_line_without_traceback(
    run_json: Path, tmp_path: Path, name: str, text: str | None
) -> None:
    path = tmp_path / name
    if text is not None:
        path.write_text(text, "utf-8")
    code, out, err = _compare(run_json, path)
    assert (code, out) == (2, "")
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_json_output_and_no_overwrite(run_json: Path, euler_json: Path, tmp_path: Path) -> None:
    code, out, _ = _compare(run_json, euler_json, "--json", "-")
    doc = json.loads(out)
    assert code == 1 and doc["command"] == "compare" and doc["same"] is False
    assert any(r["name"] == CheckId.TRACKING for r in doc["differences"])
    target = tmp_path / "cmp.json"
    assert _compare(run_json, euler_json, "--json", target)[0] == 1
    assert json.loads(target.read_text("utf-8"))["same"] is False
    code, _, err = _compare(run_json, euler_json, "--json", run_json)  # an input: refused
    assert code == 2 and err.startswith("error: ")
    assert load(run_json).command == "run"  # untouched
