"""The cross-check's pages answer their question: the sweep (FAIL first, refusals grouped
by cause and folded, each row's own command, the bound where the rows carry it) and its
terminal text. Built from hand-made rows: what is tested is the page, not the physics.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

import mujoco
import pytest
from test_crosscheck_parity import URDF, _faulty
from test_report import Node, parse

from validate import crosscheck, provenance
from validate.crosscheck import erd
from validate.crosscheck.sweep import Row, Sweep
from validate.render import crosscheck_page, crosscheck_sweep
from validate.render.figures import sci
from validate.task.scenario import default_model_path

NOW = datetime(2025, 1, 31, 14, 5, 9, tzinfo=UTC)
FOLDER = "/site-packages/share/example-robot-data/robots"


def _row(robot: str, verdict: str, *, remaining: float = 1e-15, reason: str = "") -> Row:
    path = f"{FOLDER}/{robot}_description/urdf/{robot}.urdf"
    refused = verdict == "REFUSED"
    return Row(
        robot=robot, path=path, verdict=verdict, dof=0 if refused else 6,
        largest_gap=math.nan if refused else 10.0, explained_by=() if refused else ("contacts",),
        remaining=math.nan if refused else remaining,
        where="body 'fore' (joint elbow): mass 0.01 apart (relative)" if verdict == "FAIL" else "",
        reason=reason.replace("FILE", path), seconds=0.1, sha256="0" * 64,
    )  # fmt: skip


def _inertia(link: str) -> str:
    return (
        "model file FILE does not compile in MuJoCo: error 'inertia must have positive "
        f"eigenvalues' in fullinertia (element '{link}'); fix the URDF's <inertia>"
    )


NO_JOINTS = "model file FILE has no joints: its 2 links are welded to the world; pass a model"


@pytest.fixture(scope="module")
def rows() -> tuple[Row, ...]:
    return (
        _row("alpha", "PASS"),
        _row("beta", "REFUSED", reason=_inertia("base")),
        _row("gamma", "FAIL", remaining=3.3e-5),
        _row("delta", "REFUSED", reason=NO_JOINTS),
        _row("epsilon", "PASS"),
        _row("zeta", "REFUSED", reason=_inertia("finger_link")),
    )


def _sweep(rows: tuple[Row, ...]) -> Sweep:
    env = dataclasses.replace(provenance.environment(default_model_path()), model_path=FOLDER)
    return Sweep(n_states=100, seed=3, rows=rows, environment=env)


COMMAND = "python -m validate crosscheck --erd all --states 100 --seed 3 --jobs 2 --out x"


def test_rows_fail_first_and_refusals_grouped_by_cause(rows) -> None:
    s = _sweep(rows)
    assert [r.robot for r in crosscheck_sweep.judged(s)] == ["gamma", "alpha", "epsilon"]
    groups = crosscheck_sweep.refusals(s)
    assert [(g.cause, [r.robot for r in g.rows]) for g in groups] == [
        ("does not compile in MuJoCo: error 'inertia must have positive eigenvalues' in "
         "fullinertia", ["beta", "zeta"]),
        ("has no joints", ["delta"]),
    ]  # fmt: skip


def test_each_row_has_the_command_that_reproduces_it(rows) -> None:
    s = _sweep(rows)
    assert crosscheck_sweep.reproduce(s, rows[2], COMMAND) == (
        "python -m validate crosscheck --states 100 --seed 3 --erd gamma"
    )
    folders = dataclasses.replace(s, source="/data/models")
    paths = "python -m validate crosscheck a.xml more/ --atol=1e-6 --strict --summary --jobs 4"
    assert crosscheck_sweep.reproduce(folders, rows[0], paths) == (
        f"python -m validate crosscheck --atol=1e-6 --strict {rows[0].path}"
    )


def test_the_page_puts_failures_first_folds_refusals_and_gives_each_its_command(rows) -> None:
    s = _sweep(rows)
    tree = parse(crosscheck_sweep.page(s, Path("p.html"), json_path=None,
                                            command=COMMAND, date=NOW))  # fmt: skip
    table = tree.by_id("robots").find_all("tbody")[0].find_all("tr")
    assert [r.attrs["data-robot"] for r in table] == ["gamma", "alpha", "epsilon"]
    assert tree.by_id("verdict").find_all("a")[0].attrs["href"] == "#robot-1"
    assert "--erd gamma" in tree.by_id("rerun").text()
    folds = tree.by_id("refused").find_all("details")
    assert [f.attrs["data-cause"].split(":")[0] for f in folds] == [
        "does not compile in MuJoCo",
        "has no joints",
    ]
    assert all("open" not in f.attrs for f in folds)  # folded
    assert [li.attrs["data-robot"] for li in folds[0].find_all("li")] == ["beta", "zeta"]
    # Each row's file named from the robots folder, and its own command.
    beta = folds[0].find_all("li")[0]
    assert FOLDER not in beta.text() and "beta_description/urdf/beta.urdf" in beta.text()
    assert beta.find_all("code")[0].text().endswith("--erd beta")
    # Rows without a bound: no bound column rather than a column of dashes.
    assert "Bound" not in tree.by_id("robots").text()


def test_a_bound_and_its_ratio_where_the_rows_carry_the_bound(rows) -> None:
    bounded = tuple(
        dataclasses.replace(r, bound=2.2e-5 if r.verdict != "REFUSED" else math.nan) for r in rows
    )
    s = _sweep(bounded)
    tree = parse(crosscheck_sweep.page(s, Path("p.html"), json_path=None,
                                            command=COMMAND, date=NOW))  # fmt: skip
    gamma = tree.by_id("robot-1")
    (ratio,) = [td for td in gamma.find_all("td") if "ratio" in td.classes()]
    assert float(ratio.attrs["data-value"]) == pytest.approx(3.3e-5 / 2.2e-5)
    assert ratio.text().strip() == "1.5"
    assert "1.5 × its bound" in " ".join(tree.by_id("verdict").text().split())
    lines = crosscheck_sweep.text(s).splitlines()
    assert "x bound" in lines[1] and " 1.5 " in lines[2]


def test_the_terminal_text_is_failures_first_then_one_line_per_cause(rows) -> None:
    lines = crosscheck_sweep.text(_sweep(rows)).splitlines()
    assert lines[0] == "example-robot-data: 6 robots, 100 states each, seed 3"
    assert [line.split()[0] for line in lines[2:5]] == ["gamma", "alpha", "epsilon"]
    refused = [line for line in lines if line.startswith("  ") and "robot" not in line][3:]
    assert refused == [
        "  2 does not compile in MuJoCo: error 'inertia must have positive eigenvalues' in "
        "fullinertia: beta, zeta",
        "  1 has no joints: delta",
    ]
    assert lines[-1] == "PASS: 2, FAIL: 1, REFUSED: 3"
    failing = crosscheck_sweep.text(_sweep(rows), failing_only=True).splitlines()
    assert [line.split()[0] for line in failing[2:-2]] == ["gamma"]


# --- One cross-check, --against another file: "Same robot?" and what to edit. ---


@pytest.fixture(scope="module")
def arm3(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The parity test's URDF, MuJoCo's MJCF of it, and that MJCF with the forearm 1 %
    heavier (0.909 kg, not 0.9)."""
    folder = tmp_path_factory.mktemp("arm3")
    urdf, mjcf, heavy = folder / "arm3.urdf", folder / "arm3.xml", folder / "heavy.xml"
    urdf.write_text(URDF)
    mujoco.mj_saveLastXML(str(mjcf), mujoco.MjModel.from_xml_path(str(urdf)))
    heavy.write_text(_faulty(mjcf.read_text(), "mass"))
    return {"urdf": urdf, "mjcf": mjcf, "heavy": heavy}


def _page(r: crosscheck.Crosscheck) -> Node:
    return parse(crosscheck_page.page(r, Path("p.html"), json_path=None, command="c", date=NOW))


def test_against_says_same_robot_in_words_with_both_files_and_hashes(arm3) -> None:
    r = crosscheck.run(arm3["mjcf"], against=arm3["urdf"], n=100)
    tree = _page(r)
    same = tree.by_id("same-robot")
    assert same.find_all("h2")[0].text() == "Same robot? Yes"
    assert tree.by_id("same-robot-answer").text().startswith("The two files are the same robot")
    text = same.text()
    for path in (arm3["mjcf"], arm3["urdf"]):
        assert str(path) in text and provenance.sha256(path) in text
    assert r.against_sha256 in tree.by_id("provenance").text()
    assert all(n.attrs.get("id") != "edit" for n in tree.iter())


def test_a_failing_against_names_the_body_and_the_value_to_edit(arm3) -> None:
    r = crosscheck.run(arm3["heavy"], against=arm3["urdf"], n=100)
    assert not r.passed
    tree = _page(r)
    assert tree.by_id("same-robot").find_all("h2")[0].text() == "Same robot? No"
    edit = " ".join(tree.by_id("edit").text().split())
    assert "in heavy.xml the mass of body 'fore' (joint elbow) (<inertial mass>)" in edit
    assert "0.909 kg there, to 0.9 kg, as arm3.urdf has it" in edit
    banner = " ".join(tree.by_id("verdict").text().split())
    assert "Differs first: body 'fore' (joint elbow), its mass: 0.909 kg in heavy.xml, 0.9 kg" in (
        banner
    )
    # The answer before the numbers that lead to it: same robot, bodies, then the gap.
    order = [n.attrs["id"] for n in tree.iter() if n.tag == "section" and "id" in n.attrs]
    assert order.index("same-robot") < order.index("bodies") < order.index("gap")
    caption = tree.by_id("fig-gap").find_all("figcaption")[0].text()
    assert f"{sci(r.remaining.max)} N·m remains, {sci(r.remaining.max / r.bound)} times" in caption


def test_effects_the_model_does_not_have_are_folded(arm3) -> None:
    r = crosscheck.run(arm3["mjcf"], against=arm3["urdf"], n=100)
    tree = _page(r)
    folded = tree.by_id("still")
    assert folded.tag == "details" and "open" not in folded.attrs
    hidden = [tr.attrs["data-effect"] for tr in folded.find_all("tr") if "data-effect" in tr.attrs]
    shown = [
        tr.attrs["data-effect"]
        for tr in tree.by_id("attribution").find_all("tr")
        if "data-effect" in tr.attrs and tr.attrs["data-effect"] not in hidden
    ]
    assert sorted(hidden + shown) == sorted(s.effect for s in r.steps)
    steps = {s.effect: s for s in r.steps}
    assert hidden and all(steps[e].torque == 0 and not steps[e].explains for e in hidden)
    assert all(steps[e].torque > 0 or steps[e].explains for e in shown)


def test_one_file_names_what_the_libraries_read_differently() -> None:
    r = crosscheck.run(erd.find("bolt"), n=50)
    assert not r.passed and r.differences
    banner = " ".join(_page(r).by_id("verdict").text().split())
    d = r.differences[0]
    assert f"Differs first: body {d.body!r} (joint {d.joint}), its {d.quantity}: MuJoCo reads" in (
        banner
    )
    assert f"likely {d.cause}" in banner


def test_the_gap_figure_is_one_bar_a_step_and_the_page_imports_no_matplotlib(arm3) -> None:
    r = crosscheck.run(arm3["heavy"], n=50)
    svg = _page(r).by_id("fig-gap").find_all("svg")[0]
    bars = [p for p in svg.find_all("path") if p.attrs.get("fill") == "#3a6ea5"]
    assert len(bars) == 1 and bars[0].attrs["d"].count("Z") == len(r.steps) + 1
    labels = [
        t.text() for t in svg.find_all("text") if "rotate(-20" in t.attrs.get("transform", "")
    ]
    assert labels == ["as loaded", *(s.done for s in r.steps)]
    assert f"bound {sci(r.bound)} N·m" in svg.text()
    # In a fresh process: matplotlib's import alone cost the page about 1 s.
    code = (
        "import sys; from pathlib import Path; from validate import crosscheck; "
        "from validate.render import crosscheck_page; "
        f"crosscheck_page.page(crosscheck.run(Path({str(arm3['heavy'])!r}), n=20), "
        "Path('p.html'), json_path=None); print('matplotlib' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
