"""The cross-check's cautions: self-collision in most states, contact forces far beyond the
robot's weight. They inform (terminal and page); the verdict is the same without them."""

from __future__ import annotations

from pathlib import Path

import pytest

from validate.__main__ import main
from validate.checks import tolerances
from validate.crosscheck import run

DATA = Path(__file__).parent / "data" / "cautions"


def test_self_collision_in_every_state_is_a_caution() -> None:
    r = run(DATA / "siblings.xml", n=100)
    assert r.cautions.self_contact_states == 100
    assert r.cautions.self_contact_pair == "left / right"
    assert len(r.cautions.lines) == 1
    assert "collides with itself in 100 of 100 sampled states" in r.cautions.lines[0]
    assert r.passed  # a caution informs; the contacts are explained, the verdict stands


def test_an_excluded_pair_is_no_caution(tmp_path: Path) -> None:
    text = (
        (DATA / "siblings.xml")
        .read_text()
        .replace(
            "</worldbody>", '</worldbody><contact><exclude body1="left" body2="right"/></contact>'
        )
    )
    (tmp_path / "excluded.xml").write_text(text)
    r = run(tmp_path / "excluded.xml", n=100)
    assert r.cautions.self_contact_states == 0
    assert r.cautions.lines == ()


def test_contact_with_the_floor_is_not_self_collision_but_huge_forces_are_a_caution() -> None:
    r = run(DATA / "sunk.xml", n=100)
    assert r.cautions.self_contact_states == 0
    assert r.cautions.contact_force > tolerances.CONTACT_FORCE_CAUTION * r.cautions.weight_torque
    (line,) = r.cautions.lines
    assert "x the robot's weight torque" in line and "interpenetrate" in line


def test_forces_within_the_bound_are_no_caution() -> None:
    r = run(DATA / "siblings.xml", n=100)
    assert r.cautions.contact_force < tolerances.CONTACT_FORCE_CAUTION * r.cautions.weight_torque
    assert not any("weight torque" in line for line in r.cautions.lines)


def test_cautions_on_the_terminal_and_the_page(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["crosscheck", str(DATA / "sunk.xml"), "--states", "50", "--out", str(tmp_path)])
    assert code == 0
    assert "caution: contact and constraint forces reach" in capsys.readouterr().out
    page = (tmp_path / "crosscheck-sunk.html").read_text()
    assert "caution: contact and constraint forces reach" in page
