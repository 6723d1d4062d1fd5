"""Outputs bounded whatever the dt: the JSON and the page stay under 2 MB (the time series
decimated, every maximum exact), the full series go to --series PATH.npz only when asked
for, and a run this machine has not the memory for is refused before it starts."""

from __future__ import annotations

import dataclasses
import json
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from validate import outputs, pipeline
from validate.__main__ import main
from validate.arrays import MAX_ROWS, decimation
from validate.checks.check import CheckId
from validate.errors import ValidateError
from validate.results import Series
from validate.task import budget, plan
from validate.task.scenario import default_model_path, load_named

MB = 2**20
LIMIT = 2 * MB  # the bound on the JSON and on the page, whatever the dt
# 20 000 steps: the undecimated JSON would be ~20 MB (test_fine_run_would_exceed...).
FINE_DT = 5e-5
FINE_ROWS = 20_001


def _check(doc: dict[str, Any], name: CheckId) -> float:
    return next(c["value"] for c in doc["checks"] if c["name"] == name)


@pytest.fixture(scope="module")
def fine(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Example 3A at dt = 5e-5 s through the CLI, with --series: the folder it wrote."""
    folder = tmp_path_factory.mktemp("fine")
    args = ["example3a", "--dt", str(FINE_DT), "--out", str(folder)]
    assert main([*args, "--series", str(folder / "full.npz")]) == 0
    return folder


@pytest.fixture(scope="module")
def fine_doc(fine: Path) -> dict[str, Any]:
    return json.loads((fine / "example3a.json").read_text("utf-8"))


# The decimation itself.


def test_short_series_keep_every_row() -> None:
    d = decimation(MAX_ROWS, [np.arange(MAX_ROWS)])
    assert d.every == 1 and d.rows == d.of == MAX_ROWS
    assert np.array_equal(d.index, np.arange(MAX_ROWS))


@pytest.mark.parametrize("n", [MAX_ROWS + 1, 2 * MAX_ROWS, 10**6 + 1])
def test_long_series_are_cut_to_max_rows_with_their_extremes(n: int) -> None:
    rng = np.random.default_rng(n)
    x = rng.normal(size=(n, 2))
    y = rng.normal(size=n)
    y[n // 3] = np.nan  # a NaN is kept: the max of the kept rows is NaN, as the full one
    d = decimation(n, [x, y])
    assert d.rows <= MAX_ROWS and d.of == n
    assert d.index[0] == 0 and d.index[-1] == n - 1
    assert np.all(np.diff(d.index) > 0)
    for column in (x, np.abs(x), x[:, 1]):
        assert np.array_equal(column[d.index].max(axis=0), column.max(axis=0))
    assert np.array_equal(x[d.index].min(axis=0), x.min(axis=0))
    assert np.isnan(y[d.index].max())
    assert np.nanmax(y[d.index]) == np.nanmax(y) and np.nanmin(y[d.index]) == np.nanmin(y)
    # The regular rows are every `every`-th from the first.
    assert set(range(0, n, d.every)) <= set(d.index.tolist())


def test_too_many_extremes_for_the_rows_is_an_error() -> None:
    # Column j is largest at row 2j + 1 and smallest at row 2j + 2: 100 distinct extremes.
    x = np.zeros((200, 50))
    x[2 * np.arange(50) + 1, np.arange(50)] = 1.0
    x[2 * np.arange(50) + 2, np.arange(50)] = -1.0
    with pytest.raises(ValueError, match="no room"):
        decimation(200, [x], max_rows=100)
    assert decimation(200, [x], max_rows=103).rows <= 103  # 102 special rows, 1 regular


# A run fine enough that the full series would not fit in 2 MB.


@pytest.mark.slow
def test_fine_run_would_exceed_2_mb_undecimated(fine: Path) -> None:
    with np.load(fine / "full.npz", allow_pickle=False) as npz:
        full = {k: npz[k].tolist() for k in npz.files if k != outputs.SERIES_MARKER}
    assert len(json.dumps(full)) > 5 * LIMIT  # even compact, it would be far over


@pytest.mark.slow
def test_fine_run_json_and_page_are_under_2_mb(fine: Path, fine_doc: dict[str, Any]) -> None:
    assert (fine / "example3a.json").stat().st_size <= LIMIT
    assert (fine / "example3a.html").stat().st_size <= LIMIT
    for series in (fine_doc["series"], fine_doc["energy"]["series"]):
        d = series["decimation"]
        assert d["of"] == FINE_ROWS and d["max_rows"] == MAX_ROWS
        assert d["rows"] == len(d["index"]) == len(series["t"]) <= MAX_ROWS
        assert d["index"][0] == 0 and d["index"][-1] == FINE_ROWS - 1
        assert d["every"] > 1


@pytest.mark.slow
def test_fine_run_maxima_of_the_json_rows_are_the_checks_values(
    fine_doc: dict[str, Any],
) -> None:
    s, e = fine_doc["series"], fine_doc["energy"]
    tracking = fine_doc["tracking"]
    assert max(s["error"]) == _check(fine_doc, CheckId.TRACKING) == tracking["max_error_m"]
    assert max(abs(x) for x in s["cross_track"]) == tracking["max_cross_track_m"]
    assert max(abs(x) for x in s["along_track"]) == tracking["max_along_track_m"]
    assert s["error"][-1] == tracking["final_error_m"]
    residual = max(abs(x) for x in e["series"]["residual_mujoco"])
    assert residual == e["max_residual_mujoco_j"] == _check(fine_doc, CheckId.ENERGY_MUJOCO)
    residual = max(abs(x) for x in e["series"]["residual_point_mass"])
    assert residual == e["max_residual_point_mass_j"]
    assert residual == _check(fine_doc, CheckId.ENERGY_POINT_MASS)


@pytest.mark.slow
def test_fine_run_series_file_holds_every_row(fine: Path, fine_doc: dict[str, Any]) -> None:
    with np.load(fine / "full.npz", allow_pickle=False) as npz:
        assert str(npz[outputs.SERIES_MARKER]) == outputs.SERIES_FORMAT
        assert float(npz["dt"]) == FINE_DT
        assert npz["t"].shape == (FINE_ROWS,) and npz["p_sim"].shape == (FINE_ROWS, 2)
        assert npz["parts_coriolis"].shape == (FINE_ROWS, 2)
        assert npz["energy_residual_mujoco"].shape == (FINE_ROWS,)
        # The JSON's rows are the file's rows at the JSON's index, bit for bit.
        index = fine_doc["series"]["decimation"]["index"]
        for name in ("t", "error", "p_sim", "tau_rnea"):
            assert np.array_equal(npz[name][index], np.array(fine_doc["series"][name]))
        assert np.array_equal(
            npz["parts_gravitational"][index],
            np.array(fine_doc["series"]["parts"]["gravitational"]),
        )
        index = fine_doc["energy"]["series"]["decimation"]["index"]
        assert np.array_equal(
            npz["energy_work"][index], np.array(fine_doc["energy"]["series"]["work"])
        )
        assert npz["error"].max() == fine_doc["tracking"]["max_error_m"]


def test_longest_numbers_stay_under_2_mb(example3a_results) -> None:
    """The worst case of arrays.MAX_ROWS: every number of every series at its longest."""
    n = 100_001
    longest = -1.2345678901234567e-100
    assert len(repr(longest)) == 24

    def full(*shape: int) -> np.ndarray:
        return np.full((n, *shape), longest)

    series = Series(
        t=full(), p_cmd=full(2), p_sim=full(2), p_elbow=full(2), cross_track=full(),
        along_track=full(), error=full(), theta=full(2), omega=full(2), alpha=full(2),
        q_sim=full(2), tau_analytic=full(2), tau_rnea=full(2), tau_mujoco=full(2),
        parts={name: full(2) for name in example3a_results.series.parts},
    )  # fmt: skip
    energy = dataclasses.replace(
        example3a_results.energy, t=full(), work=full(), kinetic=full(), potential=full(),
        mujoco_kinetic=full(), mujoco_potential=full(),
    )  # fmt: skip
    worst = dataclasses.replace(example3a_results, series=series, energy=energy)
    doc = json.loads(text := worst.to_json())
    rows = doc["series"]["decimation"]["rows"]
    assert MAX_ROWS - 10 <= rows <= MAX_ROWS  # regular rows; constant columns add none
    # Scaled to MAX_ROWS rows (the rest of the results scaled too: an overestimate).
    assert len(text.encode()) * MAX_ROWS / rows <= LIMIT, len(text.encode())


def test_torque_differences_keep_their_maxima() -> None:
    n = 5 * MAX_ROWS
    rng = np.random.default_rng(1)
    two = {name: rng.normal(size=(n, 2)) for name in ("p_cmd", "p_sim", "p_elbow")}
    one = {name: rng.normal(size=n) for name in ("cross_track", "along_track", "error")}
    tau = {name: rng.normal(size=(n, 2)) for name in ("tau_analytic", "tau_rnea", "tau_mujoco")}
    motion = {name: rng.normal(size=(n, 2)) for name in ("theta", "omega", "alpha", "q_sim")}
    s = Series(t=np.arange(n) * 1e-3, **two, **one, **tau, **motion, parts={})
    d = s.decimated()
    assert len(d.t) <= MAX_ROWS
    for a, b in (("tau_analytic", "tau_rnea"), ("tau_rnea", "tau_mujoco")):
        full = np.abs(getattr(s, a) - getattr(s, b)).max(axis=0)
        assert np.array_equal(np.abs(getattr(d, a) - getattr(d, b)).max(axis=0), full)


# --series: only when asked for, and never over a file of the user's.


def _refused(args: list[str], out: Path, capsys: pytest.CaptureFixture[str]) -> str:
    """Asserts exit 2, one line on stderr, and no results written."""
    assert main(["example3a", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert not (out / "example3a.json").exists()
    return err


@pytest.mark.slow
def test_no_series_file_unless_asked(tmp_path: Path) -> None:
    assert main(["example3a", "--out", str(tmp_path), "--no-report"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["example3a.json"]


@pytest.mark.slow
def test_series_file_replaces_its_own_kind(fine: Path, tmp_path: Path) -> None:
    target = tmp_path / "again.npz"
    target.write_bytes((fine / "full.npz").read_bytes())
    assert main(["example3a", "--out", str(tmp_path), "--no-report", "--series", str(target)]) == 0
    with np.load(target, allow_pickle=False) as npz:
        assert npz["t"].shape == (1001,)  # the new run's, at dt = 1 ms


def _save_bare_npy(path: Path) -> None:
    """A lone .npy array (not a zip) under a .npz name."""
    with path.open("wb") as f:
        np.save(f, np.arange(3))


@pytest.mark.parametrize(
    ("name", "make", "message"),
    [
        ("text.npz", lambda p: p.write_text("my notes"), "not a validate series file"),
        ("data.npz", lambda p: np.savez(p, x=np.arange(3)), "not a validate series file"),
        ("bare.npz", lambda p: _save_bare_npy(p), "not a validate series file"),
        ("fake.npz", lambda p: np.savez(p, validate_series=np.array("x")), "not a validate"),
        ("folder.npz", lambda p: p.mkdir(), "is a directory"),
        ("series.csv", lambda p: None, "must end in .npz"),
    ],
)
def test_series_refuses_foreign_paths(tmp_path, capsys, name, make, message) -> None:
    target = tmp_path / name
    make(target)
    before = target.read_bytes() if target.is_file() else None
    out = tmp_path / "out"
    assert message in _refused(["--series", str(target)], out, capsys)
    assert (target.read_bytes() if target.is_file() else None) == before


def test_series_refuses_the_runs_other_files(tmp_path, capsys) -> None:
    same = tmp_path / "x.npz"
    err = _refused(["--json", str(same), "--series", str(same)], tmp_path, capsys)
    assert "is the run's results file" in err and not same.exists()


# Memory: estimated before the run, refused when the machine has not got it.


def test_estimate_just_inside_passes_just_outside_refuses(monkeypatch) -> None:
    sc = load_named("example3a")
    need = budget.memory_estimate(sc)
    monkeypatch.setattr(budget, "available_memory", lambda: need)
    budget.refuse_beyond_memory(sc)
    monkeypatch.setattr(budget, "available_memory", lambda: need - 1)
    with pytest.raises(ValidateError, match="GB of memory"):
        budget.refuse_beyond_memory(sc)


def test_run_beyond_memory_is_refused_before_it_starts(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setattr(budget, "available_memory", lambda: 300 * MB)
    err = _refused(["--dt", "1e-5", "--series", str(tmp_path / "s.npz")], tmp_path, capsys)
    assert "1e+05 steps" in err and "7e+05 simulated" in err
    assert "choose a dt of at least" in err
    assert not (tmp_path / "s.npz").exists()


def test_generated_model_is_not_left_by_a_memory_refusal(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setattr(budget, "available_memory", lambda: 10 * MB)
    assert main(["run", "example3a", "--out", str(tmp_path)]) == 2
    assert "GB of memory" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_available_memory_is_read() -> None:
    available = budget.available_memory()
    assert available is None or available > 0


@pytest.mark.slow
def test_estimate_is_not_short() -> None:
    """A whole run's traced peak (its JSON included) at 10 000 steps stays under the
    per-step part of the estimate: the libraries' part, BASE_BYTES, is not traced, and the
    run's few MB that do not grow with the steps fit in the per-step part's margin."""
    sc = load_named("example3a").with_options(dt=1e-4)
    steps = round(sc.path.duration / sc.dt)
    tracemalloc.start()
    try:
        pipeline.run(sc, model_path=default_model_path()).to_json()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= budget.BYTES_PER_STEP * steps, peak / steps


# The default run still holds what the report needs.


def test_default_json_keeps_every_row(example3a_results) -> None:
    text = example3a_results.to_json()
    assert len(text.encode()) <= LIMIT
    doc = json.loads(text)
    series = doc["series"]
    assert series["decimation"] == {
        "every": 1, "rows": 1001, "of": 1001, "max_rows": MAX_ROWS, "index": list(range(1001))
    }  # fmt: skip
    names = {
        "t", "p_cmd", "p_sim", "p_elbow", "cross_track", "along_track", "error", "theta",
        "omega", "alpha", "q_sim", "tau_analytic", "tau_rnea", "tau_mujoco", "parts",
    }  # fmt: skip
    assert set(series) == names | {"decimation"}
    assert all(len(series[k]) == 1001 for k in names - {"parts"})
    assert set(series["parts"]) == {"accelerating", "centrifugal", "coriolis", "gravitational"}
    assert series["t"] == example3a_results.series.t.tolist()
    assert series["p_sim"] == example3a_results.series.p_sim.tolist()
    assert len(doc["energy"]["series"]["t"]) == 1001
    assert example3a_results.series.decimated() is example3a_results.series


def test_dt_whose_reruns_exceed_max_steps_is_refused_before_the_run(tmp_path, capsys) -> None:
    """MAX_STEPS bounds the finest grid, the rerun at dt/4: dt = 1e-6 s on the 1 s move is
    the finest run accepted, dt = 5e-7 s is refused before any work."""
    sc = load_named("example3a")
    finest = sc.path.duration * plan.FINEST_RERUN / plan.MAX_STEPS
    assert finest == 1e-6
    budget.refuse_too_fine(sc.with_options(dt=finest))
    with pytest.raises(ValidateError, match="more than the 4e\\+06 the harness runs"):
        budget.refuse_too_fine(sc.with_options(dt=finest / 2))
    err = _refused(["--dt", "5e-7"], tmp_path, capsys)
    assert "its rerun at dt/4 (the solution verification) 8e+06" in err
    assert "choose a dt of at least 1e-06 s" in err
