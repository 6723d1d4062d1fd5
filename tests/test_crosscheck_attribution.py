"""The attribution adds up: each effect measured alone and in turn, named whenever it
moves the gap (whether or not the largest gap falls), and the verdict's "explained by",
the rows and `--allow` agree; the closed form covers or declines every passive force."""

from __future__ import annotations

import numpy as np
import pytest

from validate import crosscheck
from validate.__main__ import main
from validate.checks.check import CheckId, crosscheck_allowed_id
from validate.crosscheck.attribution import percentiles, removed

# A cart on a 200 N/m slide spring carrying a pole on a hinge with damping 0.3
# N*m*s/rad: the spring moves the torques by up to 200 * pi = 628 N, the damping by up
# to 0.3 * 5 = 1.5 N*m, on states where the spring sets the largest gap.
SPRING_DAMPER = """<mujoco><option gravity="0 0 -9.81"/>
<worldbody><body name="cart">
  <joint name="slide" type="slide" axis="1 0 0" stiffness="200" range="-3.14159 3.14159"/>
  <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
  <body name="pole">
    <joint name="hinge" type="hinge" axis="0 1 0" damping="0.3"/>
    <inertial pos="0 0 0.5" mass="0.5" diaginertia="0.01 0.01 0.001"/>
  </body>
</body></worldbody></mujoco>
"""
# A planar two-link arm with gravity compensation on both links and a fluid.
GRAVCOMP_FLUID = """<mujoco><option gravity="0 0 -9.81" density="1.2" viscosity="0.5"/>
<worldbody><body name="l1" gravcomp="1">
  <joint name="j1" axis="0 1 0"/>
  <inertial pos="0.3 0 0" mass="1" diaginertia="0.01 0.02 0.02"/>
  <body name="l2" pos="0.6 0 0" gravcomp="0.5">
    <joint name="j2" axis="0 1 0"/>
    <inertial pos="0.3 0 0" mass="1" diaginertia="0.01 0.02 0.02"/>
  </body>
</body></worldbody></mujoco>
"""
# The same arm without gravcomp and fluid, with a fixed tendon coupling the joints that
# is a spring and a damper (the joints have neither).
TENDON = """<mujoco><option gravity="0 0 -9.81"/>
<worldbody><body name="l1">
  <joint name="j1" axis="0 1 0"/>
  <inertial pos="0.3 0 0" mass="1" diaginertia="0.01 0.02 0.02"/>
  <body name="l2" pos="0.6 0 0">
    <joint name="j2" axis="0 1 0"/>
    <inertial pos="0.3 0 0" mass="1" diaginertia="0.01 0.02 0.02"/>
  </body>
</body></worldbody>
<tendon><fixed name="coupling" stiffness="3" damping="0.7">
  <joint joint="j1" coef="1"/><joint joint="j2" coef="-1"/>
</fixed></tendon></mujoco>
"""
MODELS = {
    "spring_damper": (SPRING_DAMPER, ("damping", "springs")),
    "gravcomp_fluid": (GRAVCOMP_FLUID, ("gravcomp", "fluid")),
    "tendon": (TENDON, ("damping", "springs")),
}


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict[str, crosscheck.Crosscheck]:
    folder = tmp_path_factory.mktemp("attribution")
    found = {}
    for name, (text, _) in MODELS.items():
        path = folder / f"{name}.xml"
        path.write_text(text)
        found[name] = crosscheck.run(path, n=300)
    return found


def _steps(result: crosscheck.Crosscheck) -> dict[str, crosscheck.attribution.Step]:
    return {s.effect: s for s in result.steps}


def test_an_effect_that_moves_the_torques_but_not_the_maximum_is_named(results) -> None:
    r = results["spring_damper"]
    steps = _steps(r)
    damping, springs = steps["damping"], steps["springs"]
    # Removing damping leaves the largest gap where it was (the spring sets it) ...
    assert abs(r.plain.max - damping.after.max) <= 0.01 * r.plain.max
    # ... yet it moves the torques by b * |qd| up to 0.3 * 5 = 1.5 N*m, and is named.
    assert 1.3 < damping.torque <= 0.3 * crosscheck.QD_MAX
    assert damping.moves_alone == pytest.approx(damping.torque, rel=1e-12)
    assert damping.explains and springs.explains
    assert 600 < springs.torque <= 200 * 3.14159
    assert r.explained_by == ("damping", "springs")
    assert r.explained_gap.max <= r.bound and r.passed
    assert "explained by: damping, springs" in r.verdict()


def test_gravcomp_and_fluid_are_measured_on_their_own(results) -> None:
    r = results["gravcomp_fluid"]
    steps = _steps(r)
    assert r.explained_by == ("gravcomp", "fluid")
    assert steps["gravcomp"].torque > 1.0 and steps["fluid"].torque > 1.0
    # The springs row no longer stands in for them; gravity is aligned, not "off".
    assert steps["springs"].torque == 0.0 and not steps["springs"].explains
    assert steps["gravity"].done == "gravity aligned"
    assert "bodies compensated [('l1', 1.0), ('l2', 0.5)]" in steps["gravcomp"].model_has
    assert "explained by: gravcomp, fluid" in r.verdict() and r.passed


def test_tendon_rows_show_the_tendons(results) -> None:
    steps = _steps(results["tendon"])
    assert "tendon damping [('coupling', 0.7)]" in steps["damping"].model_has
    assert "tendon stiffness [('coupling', 3.0)]" in steps["springs"].model_has
    assert steps["damping"].explains and steps["springs"].explains


@pytest.mark.parametrize("name", ["gravcomp_fluid", "tendon"])
def test_closed_form_declines_what_it_does_not_model_and_passes(results, name) -> None:
    """Before: the closed form failed by 15 N*m on gravcomp + fluid (rigid gap 9e-15)."""
    r = results[name]
    cf = r.closed_form
    assert cf.arm is not None and cf.vs_mujoco <= r.bound and cf.vs_rnea <= r.bound
    assert cf.declined.startswith("declined: ")
    words = {"gravcomp_fluid": ("gravity compensation", "fluid"), "tendon": ("tendon",)}[name]
    assert all(w in cf.declined for w in words)
    check = next(c for c in r.checks if c.name == CheckId.CROSSCHECK_CLOSED_FORM_MJ_INVERSE)
    assert check.passed and "declined" in check.detail


@pytest.mark.parametrize("name", sorted(MODELS))
def test_allowing_exactly_the_named_effects_passes_and_fewer_fails(results, name, tmp_path) -> None:
    text, named = MODELS[name]
    assert results[name].explained_by == named
    path = tmp_path / "m.xml"
    path.write_text(text)
    exact = crosscheck.run(path, n=300, allow=named)
    assert exact.passed, exact.verdict()
    for missing in named:
        fewer = tuple(e for e in named if e != missing)
        r = crosscheck.run(path, n=300, allow=fewer)
        check = next(c for c in r.checks if c.name == crosscheck_allowed_id(removed(fewer)))
        assert not check.passed and f"not allowed: {missing} (moves it by" in check.detail


def test_cli_allow_springs_alone_fails_naming_damping(tmp_path, capsys) -> None:
    path = tmp_path / "sd.xml"
    path.write_text(SPRING_DAMPER)
    common = ["crosscheck", str(path), "--states", "300", "--no-report"]
    assert main([*common, "--allow", "springs", "--out", str(tmp_path / "a")]) == 1
    assert "not allowed: damping" in capsys.readouterr().out
    both = ["--allow", "springs", "--allow", "damping"]
    assert main([*common, *both, "--out", str(tmp_path / "b")]) == 0


def test_rows_say_what_was_done(results) -> None:
    done = [s.done for s in results["spring_damper"].steps]
    assert done == [
        "contacts off", "constraints off", "gravity compensation off", "fluid forces off",
        "damping off", "springs off", "armature zeroed", "gravity aligned",
    ]  # fmt: skip


def test_removing_an_absent_effect_changes_nothing_so_its_pass_is_skipped(tmp_path) -> None:
    """The skip is exact: on a model without them, removing gravcomp, fluid, springs and
    armature leaves mj_inverse bit for bit as it was, which is why Pair leaves them out."""
    from validate.engines import inertial, mujoco_model

    path = tmp_path / "sd.xml"
    path.write_text(SPRING_DAMPER.replace('stiffness="200"', ""))
    model, _ = mujoco_model.load(path)
    q, qd, qdd = crosscheck.sample_states([(-1.0, 1.0)] * 2, n=50, seed=2, qd_max=5, qdd_max=20)
    full = mujoco_model.inverse(model, q, qd, qdd)
    absent = inertial.absent_effects(
        model, contact_states=full.contact_states, constraint_states=full.constraint_states
    )
    assert absent == {"contacts", "constraints", "gravcomp", "fluid", "springs", "armature"}
    removed = mujoco_model.inverse(
        model, q, qd, qdd, off=("gravcomp", "fluid", "springs", "armature")
    )
    assert (removed.tau == full.tau).all()
    # Damping is present: removing it does change the torques.
    assert not (mujoco_model.inverse(model, q, qd, qdd, off=("damping",)).tau == full.tau).all()


def test_allowed_check_is_named_by_what_was_done(tmp_path) -> None:
    """Allowing gravity aligns Pinocchio's gravity with MuJoCo's (it is not switched off),
    and the check's name says so; as loaded the same model fails."""
    path = tmp_path / "moon.xml"
    # Pinocchio's MJCF parser ignores <option gravity>: it keeps (0, 0, -9.81).
    path.write_text(TENDON.replace('gravity="0 0 -9.81"', 'gravity="0 0 -1.62"'))
    aligned = crosscheck.run(path, n=50, allow=("armature", "gravity"))
    name = "crosscheck: mj_inverse vs RNEA with armature zeroed, gravity aligned"
    assert crosscheck_allowed_id(removed(("gravity", "armature"))) == name
    assert "gravity" in aligned.explained_by
    assert name in [c.name for c in aligned.checks]
    assert not any("gravity off" in c.name for c in aligned.checks)
    loaded = crosscheck.run(path, n=50, allow=())
    check = next(c for c in loaded.checks if c.name == "crosscheck: mj_inverse vs RNEA as loaded")
    assert not check.passed and "not allowed: " in check.detail and "gravity" in check.detail


# SPRING_DAMPER with the pole's damping on its motor instead (MuJoCo 4's actuator damping,
# a passive force): damping and springs switched off together clear mjDSBL_DAMPER and zero
# the damping coefficients instead, which must take the actuator's along.
ACTUATOR_DAMPER = SPRING_DAMPER.replace(' damping="0.3"', "").replace(
    "</worldbody>", '</worldbody><actuator><motor joint="hinge" damping="0.3"/></actuator>'
)


def test_actuator_damping_is_switched_off_with_the_damping(tmp_path) -> None:
    """With damping (and springs) off, mj_inverse is the rigid body's to round-off, and the
    attribution's rigid-body gap is within its bound; as loaded the motor's damping moves
    the pole's torque by 0.3 |qd|, up to 1.5 N*m."""
    from validate.engines import mujoco_model

    path = tmp_path / "actuator_damper.xml"
    path.write_text(ACTUATOR_DAMPER)
    model, _ = mujoco_model.load(path)
    assert model.actuator_damping.tolist() == [0.3] and not model.dof_damping.any()
    q, qd, qdd = crosscheck.sample_states([(-1.0, 1.0)] * 2, n=50, seed=2, qd_max=5, qdd_max=20)
    bare = tmp_path / "bare.xml"
    bare.write_text(SPRING_DAMPER.replace(' damping="0.3"', "").replace(' stiffness="200"', ""))
    rigid, _ = mujoco_model.load(bare)
    want = mujoco_model.inverse(rigid, q, qd, qdd).tau
    for off in (("damping",), ("damping", "springs")):
        got = mujoco_model.inverse(model, q, qd, qdd, off=off).tau
        if off == ("damping",):  # the spring is still on: compare its joint without it
            got, want_here = got[:, 1], want[:, 1]
        else:
            want_here = want
        # Both are one mj_inverse of the same rigid arm: equal but for a few ulp of 10 N*m.
        assert abs(got - want_here).max() <= 1e-12, off
    loaded = mujoco_model.inverse(model, q, qd, qdd).tau
    assert 1.0 < abs(loaded[:, 1] - want[:, 1]).max() <= 0.3 * 5
    r = crosscheck.run(path, n=50)
    assert "damping" in r.explained_by and r.passed, r.verdict()


@pytest.mark.parametrize("n", [1, 2, 3, 7, 100, 1000, 20001])
def test_the_gaps_percentiles_are_numpys_bit_for_bit(n) -> None:
    rng = np.random.default_rng(n)
    for x in (rng.random(n), rng.integers(0, 3, n).astype(float), 10.0 ** rng.normal(0, 8, n)):
        expected = np.percentile(x, [50, 90, 99])
        assert np.array_equal(percentiles(x), expected), (x, expected)
    with_nan = rng.random(n)
    with_nan[0] = np.nan
    assert np.isnan(percentiles(with_nan)).all()


# One body on a hinge, and what each variant adds of contacts or constraint rows.
_ONE = """<mujoco><worldbody>{world}<body name="b" pos="0 0 0.05">
  <joint name="j" type="hinge" axis="0 1 0" {joint}/>
  <inertial pos="0.1 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>{geom}
  <body name="c" pos="0.2 0 0"><joint name="k" type="hinge" axis="0 1 0"/>
  <inertial pos="0.1 0 0" mass="1" diaginertia="0.01 0.01 0.01"/></body>
</body></worldbody>{extra}</mujoco>"""
_ROWS = {  # variant: (its parts, may_touch, may_constrain)
    "bare": ({}, False, False),
    "one geom": ({"geom": '<geom type="sphere" size="0.1"/>'}, False, False),
    "floor and geom": ({"world": '<geom type="plane" size="1 1 0.1"/>',
                        "geom": '<geom type="sphere" size="0.1"/>'}, True, False),
    "limit": ({"joint": 'range="-0.1 0.1"'}, False, True),
    "friction loss": ({"joint": 'frictionloss="0.5"'}, False, True),
    "equality": ({"extra": '<equality><joint joint1="j" joint2="k"/></equality>'}, False, True),
    "tendon limit": ({"extra": '<tendon><fixed name="t" range="-0.1 0.1"><joint joint="j" '
                      'coef="1"/></fixed></tendon>'}, False, True),
}  # fmt: skip


@pytest.mark.parametrize("variant", _ROWS)
def test_rows_a_model_cannot_make_are_known_absent_before_the_passes(variant) -> None:
    """The attribution plans no pass for contacts (constraints) where may_touch
    (may_constrain) says none can be: it must say so only where no state has them."""
    import mujoco

    from validate.crosscheck.attribution import may_constrain, may_touch
    from validate.crosscheck.states import sample_states
    from validate.engines.mujoco_model import inverse

    parts, touch, constrain = _ROWS[variant]
    text = _ONE.format(**{"world": "", "joint": "", "geom": "", "extra": "", **parts})
    model = mujoco.MjModel.from_xml_string(text)
    assert (may_touch(model), may_constrain(model)) == (touch, constrain)
    q, qd, qdd = sample_states([(-np.pi, np.pi)] * 2, n=200, seed=0, qd_max=5, qdd_max=20)
    found = inverse(model, q, qd, qdd, off=())
    # Where one can be, the states show it: the variants are not vacuous.
    assert (found.contact_states > 0, found.constraint_states > 0) == (touch, constrain)
