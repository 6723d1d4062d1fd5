"""Every page type on a phone: headless Chromium at 420 px (mobile emulation) must not
scroll sideways, must keep every figure's text at 9 px or more, and the Euler FAIL page
must name the one command to rerun, `--integrator rk4` (the --against FAIL page the value
to edit, the sweep its failing robot's own command, track's Euler FAIL its rerun).
Screenshots of every page type at 1400 and 420 px are saved under pytest's tmp dir for a
person to look at.

The engines page is drawn from a made-up side by side (its layout is the question here,
not Warp's numbers: the Warp extra is optional); the others from real runs.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import mujoco
import numpy as np
import pytest
from test_browser import DevTools, browser, problems
from test_crosscheck_parity import URDF, _faulty

from validate import crosscheck, outputs, pipeline, sidebyside, track, track_sweep
from validate.checks.check import CheckId, find
from validate.crosscheck import erd, sweep
from validate.engines.mujoco_warp import EngineInfo
from validate.render import crosscheck_page, crosscheck_sweep, html, track_page
from validate.results import to_json
from validate.task.scenario import default_model_path, load_named
from validate.task.track import Track

PHONE, DESKTOP = 420, 1400
NOW = datetime.now(UTC)

# Per page: the document's width, and the smallest figure text as drawn [px] (its font
# size in the SVG's units times the SVG's drawn width over its viewBox's).
LAYOUT = """(() => {
  const sizes = [...document.querySelectorAll('figure svg')].flatMap(svg => {
    const scale = svg.getBoundingClientRect().width / svg.viewBox.baseVal.width;
    return [...svg.querySelectorAll('text')].filter(t => t.textContent.trim())
      .map(t => parseFloat(getComputedStyle(t).fontSize) * scale);
  });
  return {
    scrollWidth: document.documentElement.scrollWidth,
    innerWidth: window.innerWidth,
    smallestFigureText: sizes.length ? Math.min(...sizes) : null,
    verdictRight: Math.max(...[...document.querySelectorAll('td.verdict')].map(
      td => td.getBoundingClientRect().right), 0),
    rerun: document.getElementById('rerun')?.textContent ?? null,
    edit: document.getElementById('edit')?.textContent ?? null,
  };
})()"""


def _write(folder: Path, name: str, result, render) -> Path:
    json_path = folder / f"{name}.json"
    json_path.write_text(to_json(result), "utf-8")
    page = outputs.page_path(json_path)
    outputs.write_atomic(page, render(page, json_path))
    return page


def _engines(results) -> sidebyside.SideBySide:
    """A side by side of made-up numbers, shaped as `engines` writes it."""
    t = np.linspace(0.0, 1.0, 201)
    small = 1e-6 * (1 + t)
    series = sidebyside.SideSeries(t, np.c_[small, small], small, 2 * small, 3 * small)
    dts = (0.025, 0.02, 0.01, 0.005, 0.0025, 0.001)
    c = tuple(1e-3 * (h / 0.025) ** 2 for h in dts)
    sweep_ = sidebyside.Sweep(dts, c, tuple(max(e, 3e-6) for e in c), c, 2, 2.0, 2.0, 3e-6,
                              0.002, "Warp's float32 state")  # fmt: skip
    checks = (find(results.checks, CheckId.WARNINGS), find(results.checks, CheckId.STABLE))
    return sidebyside.SideBySide(
        "example3a", results.settings.title, 0.001, "rk4", "pos",
        (EngineInfo("mujoco", "4.2.0", "float64", "cpu"),
         EngineInfo("warp", "4.2.0", "float32", "cpu")),
        1e-5, 120.0, series, sweep_, checks, results.environment,
    )  # fmt: skip


@pytest.fixture(scope="module")
def pages(tmp_path_factory: pytest.TempPathFactory, example3a_results) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("phone")
    sc = load_named("example3a")
    euler = pipeline.run(sc.with_options(integrator="euler"), model_path=default_model_path())
    study = pipeline.convergence_study(sc, model_path=default_model_path())
    xc = crosscheck.run(erd.find("double_pendulum_simple"), n=50)
    # A sweep with a failure, a pass and a refusal (its fold and each row's command).
    robots = sweep.sweep(["double_pendulum_simple", "bolt", "alex_psyonic_hands"], n=50)
    # --against: MuJoCo's MJCF of a URDF with one body 1 % heavier (the edit banner).
    urdf, mjcf = folder / "arm3.urdf", folder / "arm3.xml"
    urdf.write_text(URDF)
    mujoco.mj_saveLastXML(str(mjcf), mujoco.MjModel.from_xml_path(str(urdf)))
    mjcf.write_text(_faulty(mjcf.read_text(), "mass"))
    against = crosscheck.run(mjcf, against=urdf, n=50)
    tracked = track.run(Track(robot="ur5_robot", integrator="euler"),
                        urdf=erd.find("ur5_robot"))  # fmt: skip
    run = "python -m validate example3a"
    # track all's page: rows of each verdict, the refusal's reason long, as a sweep writes.
    long_reason = "none of 16 seeded start configurations moves frame 'x' along the line " * 3
    arms = track_sweep.TrackSweep(
        (track_sweep.TrackRow("ur5_robot", "FAIL", 1.62e-6, 2.0, tracked.checks[0].detail),
         track_sweep.TrackRow("kinova", "REFUSED", None, None, long_reason),
         track_sweep.TrackRow("ur10_robot", "PASS", 3.0e-7, 2.0, "frame tool0, pose by 6")),
        ("go1",), tracked.environment,
    )  # fmt: skip

    def run_page(results, command):
        return lambda page, j: html.run_page(results, page, command=command, date=NOW,
                                             json_path=j)  # fmt: skip

    return {
        "run": _write(folder, "example3a", example3a_results, run_page(example3a_results, run)),
        "run-euler": _write(folder, "euler", euler, run_page(euler, f"{run} --integrator euler")),
        "engines": _write(folder, "engines-example3a", _engines(example3a_results),
                          lambda p, j: html.engines_page(_engines(example3a_results), p,
                                                         json_path=j, command="engines",
                                                         date=NOW)),
        "crosscheck": _write(folder, "crosscheck", xc,
                             lambda p, j: crosscheck_page.page(xc, p, json_path=j)),
        "sweep": _write(folder, "crosscheck-erd", robots,
                        lambda p, j: crosscheck_sweep.page(robots, p, json_path=j,
                                                                command="sweep", date=NOW)),
        "crosscheck-against": _write(folder, "crosscheck-against", against,
                                     lambda p, j: crosscheck_page.page(against, p, json_path=j)),
        "track-euler": _write(folder, "track", tracked,
                              lambda p, j: track_page.page(tracked, p, json_path=j, date=NOW,
                                                           command="track ur5_robot")),
        "track-sweep": _write(folder, "track-erd-all", arms,
                              lambda p, j: track_page.sweep_page(arms, p, json_path=j, date=NOW,
                                                                 command="track all")),
        "convergence": _write(folder, "convergence", study,
                              lambda p, j: html.convergence_page(
                                  study, p, json_path=j, date=NOW,
                                  command="python -m validate convergence")),
    }  # fmt: skip


def _open(tab: DevTools, page: Path, width: int) -> None:
    for domain in ("Network", "Runtime", "Log", "Page"):
        tab.call(f"{domain}.enable")
    tab.call("Emulation.setDeviceMetricsOverride", width=width, height=900,
             deviceScaleFactor=1, mobile=width < 700)  # fmt: skip
    tab.call("Page.navigate", url=page.as_uri())
    tab.wait_for("Page.loadEventFired")
    tab.events = [e for e in tab.events if e.get("method") != "Page.loadEventFired"]


def test_no_page_scrolls_sideways_on_a_phone(pages: dict[str, Path], tmp_path: Path) -> None:
    found: dict[str, dict] = {}
    with browser(tmp_path / "profile", tmp_path / "chromium.log") as tab:
        for name, page in pages.items():
            for width in (DESKTOP, PHONE):
                _open(tab, page, width)
                found[f"{name}@{width}"] = tab.evaluate(LAYOUT)
                tab.screenshot(tmp_path / f"{name}-{width}.png", full_page=True)
        errors = problems(tab.events)
    assert errors == []
    for key, layout in found.items():
        width = layout["innerWidth"]
        assert layout["scrollWidth"] <= width, f"{key} scrolls sideways: {layout}"
        assert layout["verdictRight"] <= width, f"{key}: the verdict column is off-screen"
        if layout["smallestFigureText"] is not None:
            assert layout["smallestFigureText"] >= 9 - 1e-6, f"{key}: figure text {layout}"
    assert found[f"run-euler@{PHONE}"]["rerun"].endswith("--integrator rk4")
    assert found[f"run@{PHONE}"]["rerun"] is None
    assert "the mass of body 'fore'" in found[f"crosscheck-against@{PHONE}"]["edit"]
    assert found[f"sweep@{PHONE}"]["rerun"].endswith("--erd bolt")
    assert found[f"track-euler@{PHONE}"]["rerun"].startswith("track ur5_robot")
    print(f"screenshots: {tmp_path}")
