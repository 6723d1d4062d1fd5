"""Feasibility, judged before anything runs: targets out of reach or through a
singularity are refused naming the time and point; beyond the book's 90 degrees is a
warning."""

from __future__ import annotations

import json
import math

import pytest

from validate.errors import ValidateError
from validate.task import feasibility, scenario

GOOD = (scenario.resources.files("validate.task") / "scenarios" / "example3a.toml").read_text()


def task(start, end, *, l1=1.0, l2=1.0, elbow="pos", kind="bang-bang") -> scenario.Scenario:
    text = (
        GOOD.replace("start = [1.5, 0.0]", f"start = {list(start)}")
        .replace("end = [1.5, 1.0]", f"end = {list(end)}")
        .replace("l1 = 1.0", f"l1 = {l1}")
        .replace("l2 = 1.0", f"l2 = {l2}")
        .replace('elbow = "pos"', f'elbow = "{elbow}"')
        .replace("acceleration = 4.0", "accel_time = 0.2" if kind == "trapezoid" else "")
        .replace('kind = "bang-bang"', f'kind = "{kind}"')
    )
    return scenario.parse(text, source="task")


@pytest.mark.parametrize(
    ("start", "end", "lengths", "message"),
    [
        ((1.5, 0.0), (2.1, 0.0), (1.0, 1.0), r"target \(2\.1, 0\) is outside the workspace "
         r"\(reach 2 m\) at t = 1\.00 s"),
        ((0.5, 0.2), (-0.5, 0.2), (1.0, 0.6), r"outside the workspace \(reach 1\.6 m, inner "
         r"radius 0\.4 m\) at t = 0\.50 s"),
        ((1.0, 0.0), (1.9995, 0.0), (1.0, 1.0), r"singularity theta2 = 0 \(arm stretched\) at "
         r"t = 1\.00 s"),
        ((0.3, 0.02), (-0.3, 0.02), (1.0, 1.0), r"singularity theta2 = \+-pi \(arm folded\) at "
         r"t = 0\.50 s"),
    ],
    ids=["reach", "inner-radius", "stretched", "folded"],
)  # fmt: skip
@pytest.mark.parametrize("kind", scenario.PROFILES)
def test_infeasible_tasks_are_refused_with_time_and_point(start, end, lengths, message, kind):
    sc = task(start, end, l1=lengths[0], l2=lengths[1], kind=kind)
    with pytest.raises(ValidateError, match=message):
        feasibility.check(sc)


def test_beyond_the_books_90_degrees_is_a_warning_not_a_refusal(example3a, assert_close) -> None:
    near_base = feasibility.check(task((1.7, -0.6), (-0.6, 1.7)))
    assert (
        near_base.warnings and "theta2 reaches 134.23 deg at t = 0.500 s" in near_base.warnings[0]
    )
    assert "book's |theta2| <= 90 deg" in near_base.warnings[0]
    # The segment's point nearest joint 1 is (0.55, 0.55): r^2 = 0.605 m^2, law of cosines.
    assert_close(near_base.max_abs_theta2, math.acos((0.605 - 2) / 2), atol=0, rtol=1e-14,
                 msg="theta2 at the nearest point")  # fmt: skip
    book = feasibility.check(example3a)
    assert book.warnings == ()
    # At t = 0, (1.5, 0) is the line's point nearest joint 1: cos theta2 = (2.25 - 2) / 2.
    assert_close(book.max_abs_theta2, math.acos(0.125), atol=0, rtol=1e-14,
                 msg="Example 3A's largest theta2 (82.82 deg)")  # fmt: skip


@pytest.mark.parametrize(("elbow", "sign"), [("pos", ""), ("neg", "-")])
def test_the_90_degree_warning_prints_the_branchs_signed_theta2(elbow, sign) -> None:
    # Same task as above on each branch: |theta2| is the same, its sign is the branch's.
    warned = feasibility.check(task((1.7, -0.6), (-0.6, 1.7), elbow=elbow))
    assert len(warned.warnings) == 1
    assert warned.warnings[0].startswith(f"theta2 reaches {sign}134.23 deg at t = 0.500 s")
    assert "beyond the book's |theta2| <= 90 deg" in warned.warnings[0]
    assert warned.max_abs_theta2 == pytest.approx(math.radians(134.23), abs=1e-4)


def test_run_with_elbow_neg_warns_with_the_negative_theta2(tmp_path, capsys) -> None:
    from validate.__main__ import main

    code = main(["run", "long-diagonal", "--elbow", "neg", "--no-report", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert code == 0
    assert "warning: theta2 reaches -134.23 deg at t = 1.000 s, point (0.55, 0.55) m" in printed
    doc = json.loads((tmp_path / "long-diagonal.json").read_text("utf-8"))
    assert len(doc["warnings"]) == 1 and "-134.23 deg" in doc["warnings"][0]
