"""`crosscheck --erd all` on a few small robots (the whole sweep is a benchmark, not a
test): one row each, a verdict or a one-line reason, one JSON."""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime

from validate import crosscheck
from validate.__main__ import main
from validate.crosscheck import erd, sweep
from validate.render import crosscheck_page, crosscheck_sweep

SMALL = ["double_pendulum_simple", "double_pendulum", "TwoDofs"]


def test_a_few_small_robots_get_a_row_each() -> None:
    s = sweep.sweep(SMALL, n=50)
    assert [r.robot for r in s.rows] == SMALL
    pendulum = s.rows[0]
    assert pendulum.verdict == "PASS" and pendulum.dof == 2
    assert pendulum.explained_by == ("contacts", "damping") and pendulum.seconds > 0
    for r in s.rows:
        assert (r.verdict == "REFUSED") == bool(r.reason)
        assert r.verdict != "REFUSED" or math.isnan(r.remaining)
    assert "PASS:" in sweep.text(s)


def test_every_file_once_by_its_shortest_name() -> None:
    names = sweep.robots()
    assert sorted(names.values()) == sorted(set(erd.models().values()))
    assert "anymal" in names and "anymal_c_simple/anymal" in names
    assert "anymal_b_simple/anymal" not in names  # the same file as "anymal"


def test_cli_writes_one_summary_json(tmp_path, monkeypatch, capsys) -> None:
    every = sweep.robots()
    monkeypatch.setattr(sweep, "robots", lambda: {n: every[n] for n in SMALL[:2]})
    assert main(["crosscheck", "--erd", "all", "--states", "30", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "crosscheck-erd-all.json").read_text())
    assert [r["robot"] for r in doc["rows"]] == SMALL[:2] and doc["passed"] is True
    assert "example-robot-data: 2 robots" in capsys.readouterr().out
    assert len(doc["environment"]["model_sha256"]) == 64
    assert all(len(r["sha256"]) == 64 for r in doc["rows"])
    page = (tmp_path / "crosscheck-erd-all.html").read_text("utf-8")
    assert 'content="validate report"' in page and 'data-robot="double_pendulum"' in page
    assert "2 robots: 2 pass, 0 fail, 0 refused" in " ".join(page.split())
    # A second sweep may replace the first.
    assert main(["crosscheck", "--erd", "all", "--states", "30", "--out", str(tmp_path)]) == 0


def _style(page: str) -> str:
    return page[page.index("<style>") : page.index("</style>")]


def test_the_page_is_the_run_pages_family_and_names_files_from_the_robots_folder(
    tmp_path,
) -> None:
    # Markup only (tests/test_browser.py renders it): the base template's stylesheet, as
    # on a cross-check page; a refusal names its file from the robots folder.
    s = sweep.sweep(["double_pendulum_simple", "alex_psyonic_hands"], n=30)
    page = crosscheck_sweep.page(
        s, tmp_path / "sweep.html", json_path=None, command="sweep", date=datetime.now(UTC)
    )
    single = crosscheck_page.page(
        crosscheck.run(erd.find("double_pendulum_simple"), n=30), tmp_path / "x.html",
        json_path=None,
    )  # fmt: skip
    assert _style(page) == _style(single) and 'content="validate report"' in page
    refused = s.rows[1]
    assert refused.verdict == "REFUSED" and refused.path in refused.reason  # the JSON's
    assert refused.path not in page
    assert "alex_description/urdf/alex_psyonic_hands.urdf does not compile in MuJoCo" in " ".join(
        page.split()
    )
