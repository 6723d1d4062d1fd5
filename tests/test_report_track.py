"""`track`'s page: a FAIL's banner says what to do (each failing check's own cause, the
one command to rerun, as on the run page), and the captions describe this run."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pytest
from test_report import Node, parse

from validate import track
from validate.checks.check import CheckId
from validate.crosscheck import erd
from validate.render import track_page
from validate.render.figures import sci
from validate.render.html import rerun_command
from validate.render.typeset import typeset_plain
from validate.task.track import Track

NOW = datetime(2025, 1, 31, 14, 5, 9, tzinfo=UTC)
UR5 = "ur5_robot"
EULER = f"python -m validate track {UR5} --integrator euler"


@pytest.fixture(scope="module")
def euler() -> track.TrackResults:
    return track.run(Track(robot=UR5, integrator="euler"), urdf=erd.find(UR5))


def _page(r: track.TrackResults, command: str) -> Node:
    return parse(track_page.page(r, Path("t.html"), json_path=None, command=command, date=NOW))


def _caption(tree: Node, fig_id: str) -> str:
    return " ".join(tree.by_id(fig_id).find_all("figcaption")[0].text().split())


def test_a_failing_track_says_the_cause_and_the_command_to_rerun(euler) -> None:
    assert not euler.passed
    tree = _page(euler, EULER)
    failing = [c for c in euler.checks if not c.passed]
    first = next(c for c in failing if c.rerun)
    assert tree.by_id("rerun").text() == rerun_command(EULER, first.rerun)
    assert tree.by_id("rerun").text().startswith(EULER)
    causes = [p.text() for p in tree.by_id("verdict").find_all("p", **{"class": "cause"})]
    # The page typesets the causes as it does every check text (render/typeset).
    assert {" ".join(typeset_plain(c.cause).split()) for c in failing if c.cause} == {
        " ".join(text.split()).removeprefix("Likely cause: ").rsplit(" (", 1)[0] for text in causes
    }


def test_the_captions_describe_this_run(euler) -> None:
    tree = _page(euler, EULER)
    tol = euler.tracking_tolerance_m
    error = _caption(tree, "fig-track-error")
    assert f"euler at dt = {euler.settings.dt:g} s" in error
    assert f"largest {sci(euler.max_error_m)} m, {sci(euler.max_error_m / tol)} times" in error
    order = _caption(tree, "fig-track-order")
    ref = euler.refinement
    assert f"falling at order {ref.observed_order:.3g}, where euler gives 1" in order
    assert all(sci(e) in order for e in ref.errors)
    torques = _caption(tree, "fig-track-torques")
    crba = next(c for c in euler.checks if c.name == CheckId.TRACK_TORQUE_CRBA)
    assert f"at most {sci(float(np.max(euler.series.tau_crba_gap)))} N·m" in torques
    assert f"(tolerance {sci(crba.tolerance)} N·m)" in torques
