"""Limits known before the run are refused before it (issue 18, items 3 and 5).

The open-loop task grows a perturbation by exp(sqrt(g / (l1 + l2)) T), so the round-off
floor of a run's positions is that times 10 N eps X: a tolerance below it is refused
(exit 2) naming the growth, and the book's own arm is never said to have other physics.
Torques above MuJoCo's mjMAXVAL and point masses mjMINVAL makes too wide are refused too;
a dt the harness would refuse is never advised; a model's own integrator and timestep,
replaced by the run's, are named.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from helpers import ROOT
from test_scale import TEMPLATE

from validate.__main__ import main
from validate.checks import conditioning, tolerances
from validate.checks.check import CheckId
from validate.task import scenario


def _toml(name: str, *, l=1.0, m1=2.268, m2=4.535, length=1.0, x=1.5, duration=1.0,
          dt=0.001) -> str:  # fmt: skip
    """Example 3A's move (x = 1.5 L, y from 0 to L, bang-bang) at the scales given."""
    return TEMPLATE.format(name=name, l=l, m1=m1, m2=m2, x=x, length=length,
                           duration=duration, a=4.0 * length / duration**2, dt=dt)  # fmt: skip


def _write(folder: Path, name: str, *, l=1.0, m1=2.268, m2=4.535, length=1.0, x=1.5,
           duration=1.0, dt=0.001, extra="") -> Path:  # fmt: skip
    path = folder / f"{name}.toml"
    text = _toml(name, l=l, m1=m1, m2=m2, x=x, length=length, duration=duration, dt=dt)
    path.write_text(text + extra, "utf-8")
    return path


def _run(capsys, toml: Path, out: Path, *args: str) -> tuple[int, str, str]:
    code = main(["run", str(toml), "--out", str(out), "--no-report", *args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _refused(code: int, out: str, err: str, folder: Path) -> str:
    """A refusal: exit 2, one line on stderr, nothing written."""
    assert code == 2, out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and not folder.exists(), list(folder.iterdir())
    return lines[0]


@pytest.mark.parametrize(("duration", "exponent"), [(5.0, "11.1"), (10.0, "22.1")])
def test_a_long_move_of_the_books_arm_is_refused_with_its_growth(tmp_path, capsys, duration,
                                                                 exponent) -> None:  # fmt: skip
    """T = 5 s: round-off of 2 m positions over 5000 steps, x6.4e4 open loop, is 1.4e-6 m,
    above the 1e-6 m tolerance; refused naming the growth, not run and called other
    physics (on main: 'use --dt 1e-05', then 'the model's physics differs')."""
    toml = _write(tmp_path, "long-move", duration=duration)
    line = _refused(*_run(capsys, toml, tmp_path / "out"), tmp_path / "out")
    assert f"open-loop error grows x e^{exponent} over {duration:g} s" in line, line
    assert "shorten the move or loosen the tolerance" in line, line
    assert "physics" not in line


def test_the_suggested_dt_of_a_long_move_is_refused_too(tmp_path, capsys) -> None:
    toml = _write(tmp_path, "long-move", duration=5.0)
    line = _refused(*_run(capsys, toml, tmp_path / "out", "--dt", "1e-05"), tmp_path / "out")
    assert "x e^11.1" in line and "a smaller dt only adds steps" in line, line


def test_the_growth_factor_is_the_inverted_pendulums(example3a) -> None:
    sc = scenario.parse(_toml("g", duration=5.0), source="g.toml")
    assert conditioning.growth(sc) == pytest.approx(math.exp(math.sqrt(9.8 / 2.0) * 5.0))
    assert conditioning.growth(example3a) == pytest.approx(9.15, abs=0.01)


def test_a_1_um_path_is_refused_on_round_off_not_run(tmp_path, capsys) -> None:
    """1e-6 m per metre of a 1 um path is 1e-12 m, below float64's round-off of positions
    of the arm's 2 m reach: refused naming the floor, the tolerance it needs, and not the
    growth (a 1 s move of the book's arm), rather than five checks failing on round-off."""
    toml = _write(tmp_path, "micro", length=1e-6)
    line = _refused(*_run(capsys, toml, tmp_path / "out"), tmp_path / "out")
    assert "above the tracking tolerance 1e-12 m" in line and "grows x e^" not in line, line
    assert "loosen the tolerance ([checks] tracking_tolerance >= 4.1e-11)" in line, line


def test_a_1_um_path_at_a_looser_tolerance_is_refused_for_its_study(tmp_path, capsys) -> None:
    """With a tracking tolerance it can meet, the convergence study still cannot see an
    order: its errors scale with the 1 um path, its round-off with the 2 m arm (on main
    three order checks failed with too few points above the floor). Refused, naming the
    path length the study needs."""
    toml = _write(tmp_path, "micro", length=1e-6, extra="[checks]\ntracking_tolerance = 1e-10\n")
    line = _refused(*_run(capsys, toml, tmp_path / "out"), tmp_path / "out")
    assert "continuous-time bound" in line and "lengthen the path (>= 0.037 m)" in line, line
    assert "grows x e^" not in line and "physics" not in line, line


@pytest.mark.parametrize("scale", [1e-2, 1.0, 1e2])
def test_the_refusal_of_a_long_move_is_the_same_at_every_length_scale(scale) -> None:
    """Lengths and path x s, duration x sqrt(s) (the same sqrt(g / l) T): the same growth,
    floors and tolerances in proportion, so the same refusal."""
    sc = scenario.parse(_toml("s", l=scale, length=scale, x=1.5 * scale,
                                    duration=5.0 * math.sqrt(scale),
                                    dt=0.001 * math.sqrt(scale)), source="s.toml")  # fmt: skip
    assert conditioning.growth(sc) == pytest.approx(math.exp(math.sqrt(4.9) * 5.0))
    with pytest.raises(Exception, match=r"x e\^11.1 over"):
        conditioning.refuse_unmeetable(sc)
    book = scenario.parse(_toml("b", l=scale, length=scale, x=1.5 * scale,
                                      duration=math.sqrt(scale),
                                      dt=0.001 * math.sqrt(scale)), source="b.toml")  # fmt: skip
    conditioning.refuse_unmeetable(book)


@pytest.mark.parametrize("mass", [1e-3, 1.0, 1e6])
def test_the_book_move_is_accepted_at_every_mass(mass) -> None:
    sc = scenario.parse(_toml("m", m1=2.268 * mass, m2=4.535 * mass), source="m.toml")
    conditioning.refuse(sc, generated=True)


def test_a_1e8_kg_arm_is_refused_naming_mjmaxval(tmp_path, capsys) -> None:
    """The book's masses x1e8: 1.25e10 N*m, which MuJoCo would zero (mjWARN_BADCTRL)."""
    toml = _write(tmp_path, "heavy", m1=2.268e8, m2=4.535e8)
    line = _refused(*_run(capsys, toml, tmp_path / "out"), tmp_path / "out")
    assert "mjMAXVAL = 1e+10" in line and "1.25e+10 N*m" in line, line


def test_a_tiny_generated_arm_is_refused_naming_mjminval(tmp_path, capsys) -> None:
    """m l^2 = 1e-6 kg*m^2: mjMINVAL's 1e-15 kg*m^2 is 1e-9 m l^2, above the audit's
    point-mass limit 1e-11 m l^2; a generated model cannot be the book's arm."""
    toml = _write(tmp_path, "tiny", l=0.1, m1=1e-4, m2=1e-4, length=0.1, x=0.15,
                  duration=1.0)  # fmt: skip
    line = _refused(*_run(capsys, toml, tmp_path / "out"), tmp_path / "out")
    assert "mjMINVAL = 1e-15" in line and "--model" in line, line


def test_euler_names_rk4_and_advises_no_refused_dt(tmp_path, capsys) -> None:
    """Euler at 1 ms would need dt <= 8.9e-7 s, whose rerun at dt/4 the harness refuses:
    the detail says no accepted dt meets the tolerance with euler and names rk4."""
    assert main(["example3a", "--integrator", "euler", "--no-report", "--out", str(tmp_path)]) == 1
    doc = json.loads((tmp_path / "example3a.json").read_text("utf-8"))
    detail = next(c for c in doc["checks"] if c["name"] == CheckId.TRACKING)["detail"]
    assert "--integrator rk4" in detail and "no accepted dt meets" in detail, detail
    assert "use --dt" not in detail, detail


def test_a_models_own_integrator_and_timestep_are_named(tmp_path, capsys) -> None:
    text = (ROOT / "models" / "twolink.xml").read_text("utf-8")
    option = '<option timestep="0.001" gravity="0 -9.8 0" integrator="RK4">'
    assert option in text
    model = tmp_path / "euler.xml"
    model.write_text(
        text.replace(option, '<option timestep="0.01" gravity="0 -9.8 0" integrator="Euler">'),
        "utf-8",
    )
    out = tmp_path / "out"
    assert main(["example3a", "--model", str(model), "--out", str(out)]) == 0
    header = capsys.readouterr().out.splitlines()[1]
    assert "the model's own <option> integrator euler and timestep 0.01 s" in header, header
    settings = json.loads((out / "example3a.json").read_text("utf-8"))["settings"]
    assert (settings["model_integrator"], settings["model_timestep"]) == ("euler", 0.01)
    assert (settings["integrator"], settings["dt"]) == ("rk4", 0.001)
    page = (out / "example3a.html").read_text("utf-8")
    assert "the model's own &lt;option&gt;: euler, 0.01 s, replaced" in page
    shipped = tmp_path / "shipped"
    assert main(["example3a", "--out", str(shipped)]) == 0
    assert "the model's own" not in (shipped / "example3a.html").read_text("utf-8")


def test_the_open_loop_floor_is_its_formula() -> None:
    tol = tolerances.open_loop_floor(2.0, 5000, 6.4e4)
    assert tol.value == pytest.approx(6.4e4 * 10 * 5000 * tolerances.EPS * 2.0)
    assert "grown x6.4e+04 open loop" in tol.reason


def test_the_energy_floor_is_of_the_energies_size() -> None:
    """A 1 um move exchanges 5.6e-5 J of energies of 15 J: the floor is 15 J's."""
    small = tolerances.energy_tolerance(5.6e-5, 1000, 14.7)
    assert small.value == pytest.approx(1e-6 * 5.6e-5 + 10 * 1000 * tolerances.EPS * 14.7)
    assert "energies up to 14.7 J" in small.reason
    # Where the work is the larger (Example 3A: 62 J against 50 J), nothing changes.
    assert tolerances.energy_tolerance(62.0, 1000, 50.0) == tolerances.energy_tolerance(62.0, 1000)
