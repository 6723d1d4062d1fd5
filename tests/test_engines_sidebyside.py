"""`python -m validate engines`: MuJoCo C and MuJoCo Warp side by side.

The Warp tests are marked `warp`, skipped without the extra, and short: the library runs
Example 3A at dt = 5 ms over a four-step sweep (200 Warp steps); one CLI test runs the
command on Example 3A at --dt 0.004 (its sweep's finest run is 1 ms, 1000 steps, about
9 s on the CPU device). The refusal without the extra runs without Warp.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from validate import sidebyside
from validate.__main__ import main
from validate.checks import engines as engine_checks
from validate.checks.check import CheckId, find
from validate.engines import mujoco_warp
from validate.outputs import PAGE_MARKER
from validate.task.scenario import default_model_path, load_named

needs_warp = pytest.mark.skipif(
    not mujoco_warp.available(), reason=f"needs the warp extra: {mujoco_warp.INSTALL}"
)
# Example 3A at 5 ms: four timesteps above float32's floor, enough to fit an order.
DT = 0.005
DTS = (0.025, 0.02, 0.01, 0.005)


@pytest.fixture(scope="module", name="shipped")
def _shipped() -> sidebyside.SideBySide:
    sc = load_named("example3a").with_options(dt=DT)
    return sidebyside.run(sc, model_path=default_model_path(), dts=DTS)


@pytest.mark.warp
@needs_warp
def test_the_shipped_arm_passes_every_check(shipped: sidebyside.SideBySide) -> None:
    assert shipped.passed, [c for c in shipped.checks if not c.passed]
    names = {c.name for c in shipped.checks}
    assert names == {
        CheckId.ENGINES_INVERSE, CheckId.ENGINES_THETA, CheckId.ENGINES_EE, CheckId.ENGINES_ORDER,
        CheckId.WARNINGS, CheckId.STABLE,
    }  # fmt: skip
    assert shipped.sweep.dts == DTS
    assert [e.precision for e in shipped.engines] == ["float64", "float32"]
    # Above the floor both engines converge at second order; C's controls in float32
    # change its error by far less than the error itself.
    sw = shipped.sweep
    for c, w, c32 in zip(sw.c, sw.warp, sw.c_float32_controls, strict=True):
        assert abs(w - c) < 0.2 * c and abs(c32 - c) < 0.01 * c
    assert shipped.sweep.floor_m is None
    assert abs(shipped.sweep.observed_order_warp - 2) <= 0.15


@pytest.mark.warp
@needs_warp
def test_a_mass_off_by_1e_3_fails_on_warp(mutant: Callable[..., Path]) -> None:
    wrong = mutant(('mass="4.535"', 'mass="4.539535"'))  # m2 (1 + 1e-3)
    sc = load_named("example3a").with_options(dt=DT)
    found = sidebyside.run(sc, model_path=default_model_path(), dts=DTS, warp_model_path=wrong)
    assert not found.passed
    for name in (CheckId.ENGINES_THETA, CheckId.ENGINES_EE, CheckId.ENGINES_INVERSE):
        c = find(found.checks, name)
        assert not c.passed, c


@pytest.mark.warp
@needs_warp
def test_a_warp_run_that_diverges_fails_stability(mutant: Callable[..., Path]) -> None:
    # Joint 2 stiffness 1e5 N*m/rad: about 150 rad/s against link 2's inertia, beyond
    # RK4's stability at the 25 and 20 ms steps (omega dt > 2.8); Warp runs it, C not.
    stiff = mutant(('<joint name="joint2"/>', '<joint name="joint2" stiffness="1e5"/>'))
    sc = load_named("example3a").with_options(dt=DT)
    found = sidebyside.run(sc, model_path=default_model_path(), dts=DTS, warp_model_path=stiff)
    stable = find(found.checks, CheckId.STABLE)
    assert not stable.passed and "Warp at dt = 0.025 s" in stable.detail, stable.detail
    assert "MuJoCo C at dt" not in stable.detail


def test_the_floor_rule_is_the_local_order_below_half() -> None:
    dts = (0.004, 0.002, 0.001, 0.0005)
    # Second order all the way: no floor.
    assert engine_checks.floor_index(dts, (16e-6, 4e-6, 1e-6, 0.25e-6), order=2) is None
    # Flat from 2 ms on (the Warp column): the floor is reached at 2 ms.
    errors = (9.09e-6, 2.87e-6, 2.95e-6, 2.9e-6)
    index = engine_checks.floor_index(dts, errors, order=2)
    assert index == 1
    assert engine_checks.floor_value(errors, index) == 2.95e-6
    # Shrinking by the square root of second order's 4 (local order 1) is the edge.
    assert engine_checks.floor_index(dts[:2], (4e-6, 2.01e-6), order=2) == 0
    assert engine_checks.floor_index(dts[:2], (4e-6, 1.99e-6), order=2) is None
    # Over less than a halving (4 to 2.5 ms) noise may hide the shrink: not judged there.
    near = (0.005, 0.004, 0.0025)
    assert engine_checks.floor_index(near, (10.5e-6, 9.1e-6, 4.6e-6), order=2) is None


def test_an_order_one_off_fails() -> None:
    dts = (0.025, 0.02, 0.01, 0.005)
    first = tuple(1e-2 * h for h in dts)
    check, order = engine_checks.order_above_floor(dts, first, expected=2, index=None, floor=None)
    assert not check.passed and abs(order - 1) < 1e-9


def test_refused_without_the_extra(monkeypatch, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(mujoco_warp, "available", lambda: False)
    code = main(["engines", "example3a", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "pip install '.[warp]'" in err and "engines" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.warp
@needs_warp
@pytest.mark.parametrize(
    "args",
    [
        ["no-such-scenario"],
        ["example3a", "--dt", "0.0007"],
        ["example3a", "--model", "nope.xml"],
        ["example3a", "--dt", "5e-7"],  # its sweep at dt/4 past plan.MAX_STEPS
    ],
)
def test_bad_input_exits_2_and_writes_nothing(args, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    code = main(["engines", *args, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1
    assert not (tmp_path / "out").exists() or list((tmp_path / "out").iterdir()) == []


@pytest.mark.warp
@needs_warp
def test_a_foreign_results_file_is_refused(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    foreign = tmp_path / "engines-example3a.json"
    foreign.write_text('{"mine": true}\n')
    code = main(["engines", "example3a", "--out", str(tmp_path)])
    assert code == 2 and "error: " in capsys.readouterr().err
    assert foreign.read_text() == '{"mine": true}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["engines-example3a.json"]


@pytest.mark.warp
@needs_warp
def test_the_command_writes_its_json_and_page(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    code = main(["engines", "example3a", "--dt", "0.004", "--out", str(out)])
    printed = capsys.readouterr().out
    doc = json.loads((out / "engines-example3a.json").read_text())
    page = (out / "engines-example3a.html").read_text()
    # The 4 and 2 ms rows: Warp still second order above its floor, which the
    # sweep finds (1 ms is at it): every check passes.
    assert code == 0 and doc["passed"] and "PASS: all 6 checks passed" in printed
    assert [c["name"] for c in doc["checks"]] == [
        CheckId.ENGINES_INVERSE, CheckId.ENGINES_THETA, CheckId.ENGINES_EE, CheckId.ENGINES_ORDER,
        CheckId.WARNINGS, CheckId.STABLE,
    ]  # fmt: skip
    for c in doc["checks"]:
        assert c["name"] in printed and f"{c['tolerance']:.3g}" in printed
    sweep = doc["sweep"]
    assert (
        len(sweep["dts"])
        == len(sweep["warp"])
        == len(sweep["c"])
        == len(sweep["c_float32_controls"])
    )
    assert sweep["floor_dt"] is not None and sweep["floor_dt"] < 0.004
    assert doc["series"]["decimation"]["of"] == 251
    assert PAGE_MARKER in page
    # Its own generated model, beside and apart from `run example3a`'s example3a.xml.
    assert sorted(p.name for p in out.iterdir()) == [
        "engines-example3a.html", "engines-example3a.json", "engines-example3a.xml"
    ]  # fmt: skip
    for fig in ("fig-engines-difference", "fig-engines-path", "fig-engines-sweep"):
        assert f'id="{fig}"' in page


def _side_by_side(integrator: str, order: int, floor: bool):  # type: ignore[no-untyped-def]
    """What the sweep's figure and text read of a SideBySide: an order-`order` sweep,
    with Warp at a 3e-6 m floor from 2.5 ms or shrinking throughout."""
    from types import SimpleNamespace

    dts = (0.01, 0.005, 0.0025, 0.00125)
    c = tuple(0.3 * dt**order for dt in dts)
    warp = (*c[:2], 3e-6, 3e-6) if floor else c
    sweep = sidebyside.Sweep(
        dts=dts, c=c, warp=warp, c_float32_controls=c, expected_order=order,
        observed_order_c=float(order), observed_order_warp=float(order),
        floor_m=3e-6 if floor else None, floor_dt=0.0025 if floor else None,
        attribution=sidebyside._attribution(
            dts, c, 2 if floor else None, 3e-6 if floor else None, order
        ),
    )  # fmt: skip
    from validate.checks import tolerances
    from validate.checks.check import make_check

    engine = SimpleNamespace(version="v", precision="float32", device="cpu")
    order_check = make_check(CheckId.ENGINES_ORDER, 0.0, tolerances.ORDER, meaning="", detail="")
    return SimpleNamespace(
        sweep=sweep, integrator=integrator, title="T", dt=0.005, elbow="pos",
        checks=(order_check,),
        engines=(engine, engine),
        environment=SimpleNamespace(model_path="m.xml", model_sha256="0" * 64),
    )  # fmt: skip


def _sweep_caption(integrator: str, order: int, floor: bool) -> str:
    from validate.render import engines_figures

    r = _side_by_side(integrator, order, floor)
    return engines_figures.sweep_figure(r).caption


def test_the_sweep_caption_says_the_integrators_order_and_its_floor() -> None:
    # Euler's sweep (engines horizontal --integrator euler): first order, no floor.
    euler = _sweep_caption("euler", 1, floor=False)
    assert "(euler) with held controls is of order 1: its error falls as dt (" in euler
    assert "dt²" not in euler and "second-order" not in euler
    assert "What sets it" not in euler and "above its floor" not in euler
    assert euler.endswith("Warp's error shrinks over the whole sweep: no float32 floor in it.")
    # RK4's, with a floor: second order, and what sets the floor.
    rk4 = _sweep_caption("rk4", 2, floor=True)
    assert "of order 2: its error falls as dt² (" in rk4 and "above its floor" in rk4
    assert "below dt = 2.5 ms" in rk4 and "What sets it: Warp's float32 state" in rk4


def test_the_sweep_text_names_a_floor_only_where_there_is_one() -> None:
    from validate.render import text

    euler = text.engines(_side_by_side("euler", 1, floor=False))
    assert "Warp 1.000, expected 1" in euler and "above its floor" not in euler
    assert "floor set by" not in euler and "No float32 floor in this sweep" in euler
    rk4 = text.engines(_side_by_side("rk4", 2, floor=True))
    assert "Warp 2.000 (above its floor), expected 2" in rk4
    assert "floor set by: Warp's float32 state" in rk4
