"""Scenario files: the shipped Example 3A, its profile parameters, and refusals of bad
input that name the key."""

from __future__ import annotations

import math

import pytest

from validate.errors import ValidateError
from validate.task import scenario

GOOD = (scenario.resources.files("validate.task") / "scenarios" / "example3a.toml").read_text()


def test_example3a_is_the_books(example3a) -> None:
    # The book's numbers, typed here only: every other test takes them from the book_arm
    # fixture, which is this scenario's arm.
    assert example3a.arm == scenario.Arm(l1=1.0, l2=1.0, m1=2.268, m2=4.535, g=9.8)
    assert (example3a.start, example3a.end, example3a.duration) == ((1.5, 0.0), (1.5, 1.0), 1.0)
    assert (example3a.acceleration, example3a.switch_time) == (4.0, 0.5)
    assert (example3a.dt, example3a.integrator, example3a.elbow) == (0.001, "rk4", "pos")


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("m2 = 4.535", "", "missing key arm.m2"),
        ("m2 = 4.535", 'm2 = "heavy"', "arm.m2 must be a number"),
        ("m2 = 4.535", "m2 = nan", "must be finite"),
        ("l1 = 1.0", "l1 = inf", "must be finite"),
        ("l1 = 1.0", "l1 = 0.0", "arm.l1 = 0.0 must be a positive"),
        ("m1 = 2.268", "m1 = -2.268", "arm.m1 = -2.268 must be a positive"),
        ("duration = 1.0", "duration = 0", "path.duration = 0.0 must be a positive"),
        ("acceleration = 4.0", "acceleration = 5.0", "set profile.acceleration = 4"),
        ('integrator = "rk4"', 'integrator = "rk5"', "is not one of euler, implicitfast, rk4"),
        ("end = [1.5, 1.0]", "end = [1.5]", "list of two numbers"),
        ('name = "example3a"', 'name = "../evil"', "name '../evil' must be"),
        ("[path]", "[paths]", "unknown key paths"),
        ("[arm]", "[arm", "not valid TOML"),
    ],
)
def test_bad_scenario_is_refused_naming_the_problem(old, new, message) -> None:
    assert old in GOOD
    with pytest.raises(ValidateError, match=message.replace("[", r"\[").replace("]", r"\]")):
        scenario.parse(GOOD.replace(old, new, 1), source="test")


def test_unknown_scenario_lists_the_known_ones() -> None:
    with pytest.raises(ValidateError, match="known scenarios: example3a"):
        scenario.load_named("example3b")


def test_with_options_revalidates(example3a) -> None:
    assert example3a.with_options(dt=0.0005, elbow=None).dt == 0.0005
    with pytest.raises(ValidateError, match="longer than the switch time"):
        example3a.with_options(dt=0.6)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("[simulation]", "[simulation]\ndtt = 0.002", "unknown key simulation.dtt"),
        ("[arm]", "[arm]\nl3 = 7.0", "unknown key arm.l3"),
        ("[path]", "[extra]\nx = 1\n[path]", "unknown key extra"),
        ("[simulation]", "[checks]\ntracking_tolerence = 1e-6\n[simulation]",
         "unknown key checks.tracking_tolerence"),
    ],
    ids=["simulation", "arm", "table", "checks"],
)  # fmt: skip
def test_misspelt_keys_are_refused_not_defaulted(old, new, message) -> None:
    with pytest.raises(ValidateError, match=message):
        scenario.parse(GOOD.replace(old, new, 1), source="test")


def test_path_of_infinite_length_is_refused() -> None:
    text = GOOD.replace("start = [1.5, 0.0]", "start = [1e308, 0.0]").replace(
        "end = [1.5, 1.0]", "end = [-1e308, 0.0]"
    )
    with pytest.raises(ValidateError, match="no finite length"):
        scenario.parse(text.replace("acceleration = 4.0", ""), source="test")


def variant(profile: str, **replace: str) -> str:
    text = GOOD.replace('kind = "bang-bang"', f'kind = "{profile}"', 1)
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new, 1)
    return text


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (variant("trapezoid", **{"acceleration = 4.0": ""}), "missing key profile.accel_time"),
        (variant("trapezoid", **{"acceleration = 4.0": "accel_time = 0.5"}), "shorter than half"),
        (variant("trapezoid", **{"acceleration = 4.0": "accel_time = -0.1"}), "must be a positive"),
        (
            variant("trapezoid", **{"acceleration = 4.0": "accel_time = 0.25\nacceleration = 4"}),
            "set profile.acceleration = 5.33333",
        ),
        (variant("quintic"), "profile.acceleration is not a parameter of a quintic profile"),
        (variant("bang-bang", **{"acceleration = 4.0": "accel_time = 0.2"}), "not a parameter"),
        (variant("s-curve"), "is not one of bang-bang, trapezoid, quintic"),
    ],
    ids=["no-ramp", "ramp-too-long", "negative-ramp", "wrong-accel", "quintic-accel",
         "bang-bang-ramp", "unknown"],
)  # fmt: skip
def test_bad_profile_parameters_are_refused(text, message) -> None:
    with pytest.raises(ValidateError, match=message):
        scenario.parse(text, source="test")


def test_profile_parameters_are_parsed() -> None:
    trapezoid = scenario.parse(
        variant("trapezoid", **{"acceleration = 4.0": "accel_time = 0.25"}), source="t"
    )
    assert (trapezoid.accel_time, trapezoid.switch_times) == (0.25, (0.25, 0.75))
    assert trapezoid.acceleration == 1.0 / (0.25 * 0.75)
    quintic = scenario.parse(variant("quintic", **{"acceleration = 4.0": ""}), source="t")
    assert (quintic.switch_times, quintic.switch_time) == ((), None)
    bang = scenario.parse(GOOD.replace("acceleration = 4.0", ""), source="t")
    assert bang.acceleration == 4.0  # derived from L and T when not declared


@pytest.mark.parametrize(
    ("profile", "parameters"),
    [("bang-bang", "acceleration = 1.0"), ("trapezoid", "accel_time = 0.25\nacceleration = 1.0")],
)  # quintic takes no acceleration at all
def test_suggested_acceleration_pasted_back_is_accepted(profile, parameters) -> None:
    # A diagonal path of length sqrt(1.25) m: its acceleration needs 15-16 digits.
    text = variant(
        profile, **{"end = [1.5, 1.0]": "end = [1.0, 1.0]", "acceleration = 4.0": parameters}
    )
    with pytest.raises(ValidateError, match=r"set profile\.acceleration = ") as refused:
        scenario.parse(text, source="test")
    suggested = str(refused.value).split("set profile.acceleration = ")[1].split(" ")[0]
    needed = scenario.parse(text.replace("acceleration = 1.0", ""), source="t").acceleration
    # Six significant digits (the old hint) would be refused again: the test can fail.
    assert not math.isclose(
        float(f"{needed:.6g}"), needed, rel_tol=scenario.PROFILE_CONSISTENCY_RTOL
    )
    pasted = scenario.parse(
        text.replace("acceleration = 1.0", f"acceleration = {suggested}"), source="t"
    )
    assert pasted.acceleration == needed == float(suggested)
