"""The cross-check's faster paths give bit for bit the numbers of the plain ones.

The MuJoCo passes of the attribution share one MjData and the as-loaded pass's position
stage (engines/mujoco_passes); RNEA runs batched through `rneaInParallel`. Each is
compared for exact equality with the plain computation: one `mujoco_model.inverse`
per combination of effects, one `pin.rnea` per state.
"""

from __future__ import annotations

import dataclasses
import itertools

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from validate import crosscheck
from validate.crosscheck import erd
from validate.crosscheck.attribution import PLANNED, Pair
from validate.crosscheck.states import sample_range, sample_states
from validate.engines import mujoco_model, mujoco_passes, pinocchio_model

# Every effect the attribution switches off, on a chain that can hit the floor: a
# slide with a spring, damping, armature and limits; hinges with friction loss, limits,
# a spring and gravity compensation; a joint equality; a tendon spring and damper with
# a limit; fluid forces; and sensors (which the shared passes skip).
RICH = """<mujoco><option gravity="0 0 -9.81" density="1.2" viscosity="0.3" {option}/>
<worldbody><geom name="floor" type="plane" size="5 5 0.1"/>
  <body name="base" pos="0 0 0.3">
    <joint name="slide" type="slide" axis="1 0 0" stiffness="50" damping="0.4" armature="0.1"
           limited="true" range="-0.2 0.2"/>
    <geom type="box" size="0.1 0.1 0.05" mass="2"/>
    <body name="l1" gravcomp="0.5">
      <joint name="j1" axis="0 1 0" damping="0.3" frictionloss="0.2" armature="0.05"
             limited="true" range="-1 1"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.04" mass="1"/>
      <body name="l2" pos="0.4 0 0">
        <joint name="j2" axis="0 1 0" stiffness="2" limited="true" range="-1.5 1.5"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.04" mass="0.7"/>
        <body name="l3" pos="0.4 0 0">
          <joint name="j3" axis="0 1 0"/>
          <geom type="sphere" pos="0.1 0 0" size="0.05" mass="0.3"/>
        </body>
      </body>
    </body>
  </body>
</worldbody>
<equality><joint joint1="j3" joint2="j2" polycoef="0 0.5 0 0 0"/></equality>
<tendon><fixed name="t" stiffness="3" damping="0.7" limited="true" range="-0.5 0.5">
  <joint joint="j1" coef="1"/><joint joint="j2" coef="-1"/>
</fixed></tendon>
<sensor><jointpos joint="j1"/><framepos objtype="body" objname="l3"/></sensor>
</mujoco>
"""
_D, _E = mujoco.mjtDisableBit, mujoco.mjtEnableBit
# Option attributes and flags that change how the position stage builds its rows.
VARIANTS = {
    "pyramidal": ("", 0, 0),
    "elliptic": ('cone="elliptic"', 0, 0),
    "sparse": ('jacobian="sparse"', 0, 0),
    "dense": ('jacobian="dense"', 0, 0),
    "diagexact": ("", 0, int(_E.mjENBL_DIAGEXACT)),
    "invdiscrete_implicit": ('integrator="implicit"', 0, int(_E.mjENBL_INVDISCRETE)),
    "contacts_disabled": ("", int(_D.mjDSBL_CONTACT), 0),
    "constraints_disabled": ("", int(_D.mjDSBL_CONSTRAINT), 0),
}
# Every combination of the effects MuJoCo switches off (gravity is Pinocchio's side).
MUJOCO_EFFECTS = tuple(e for e in mujoco_model.EFFECTS if e != "gravity")
ALL_OFFS = [
    c for r in range(1, len(MUJOCO_EFFECTS) + 1) for c in itertools.combinations(MUJOCO_EFFECTS, r)
]


def _rich(option: str, disable: int, enable: int) -> mujoco.MjModel:
    model = mujoco.MjModel.from_xml_string(RICH.format(option=option))
    model.opt.disableflags |= disable
    model.opt.enableflags |= enable
    return model


def _states(model: mujoco.MjModel, n: int, seed: int = 0):
    # Beyond the limits and down to the floor: limit, contact and friction rows on
    # some states, none on others.
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-2.0, 2.0, (n, model.nv)),
        rng.uniform(-5.0, 5.0, (n, model.nv)),
        rng.uniform(-20.0, 20.0, (n, model.nv)),
    )


def _assert_same(found: mujoco_model.Inverse, plain: mujoco_model.Inverse, what: str) -> None:
    assert np.array_equal(found.tau, plain.tau), f"{what}: torques differ"
    assert (found.contact_states, found.constraint_states, found.warnings) == (
        plain.contact_states,
        plain.constraint_states,
        plain.warnings,
    ), what


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_shared_passes_are_the_plain_passes_bit_for_bit(variant) -> None:
    model = _rich(*VARIANTS[variant])
    assert mujoco_passes.shares_position_stage(model), "the shared path must be the one tested"
    q, qd, qdd = _states(model, 60)
    found = mujoco_passes.inverses(model, q, qd, qdd, ALL_OFFS)
    plain = mujoco_model.inverse(model, q, qd, qdd)
    if variant in ("pyramidal", "elliptic"):
        # The states exercise every kind of row the switches remove.
        assert 0 < plain.contact_states < len(q) and plain.constraint_states > 0
    _assert_same(found[()], plain, f"{variant}, as loaded")
    for off in ALL_OFFS:
        _assert_same(
            found[off], mujoco_model.inverse(model, q, qd, qdd, off=off), f"{variant} {off}"
        )


def test_a_pass_that_warns_is_made_on_its_own_with_its_own_warnings() -> None:
    # 100 spheres pressed into the floor need about 100 KB for their contacts and rows;
    # an arena of 24 KB holds the model and the stack but not them, so the as-loaded pass
    # warns (too many contacts, or too many constraint rows) and the contacts-off pass
    # does not. MuJoCo 4.0 and 4.2 both warn anywhere from about 12 KB to 64 KB here
    # (4.2 sizes its arena more tightly: 4 KB and one box, this test's first form, stopped
    # warning), so the test does not rest on one release's exact sizes.
    spheres = "".join(
        f'<geom type="sphere" pos="{0.05 * (i % 10)} {0.05 * (i // 10)} 0" size=".03" mass="0.01"/>'
        for i in range(100)
    )
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><size memory="24K"/><worldbody><geom type="plane" size="5 5 .1"/>'
        '<body pos="0 0 0.1"><joint name="s" type="slide" axis="0 0 1" damping="1"/>'
        f"{spheres}</body></worldbody></mujoco>"
    )
    q, qd, qdd = _states(model, 20)
    q[:] = -0.1  # every state presses the spheres into the floor
    offs = [("contacts",), ("damping",)]
    found = mujoco_passes.inverses(model, q, qd, qdd, offs)
    plain = {off: mujoco_model.inverse(model, q, qd, qdd, off=off) for off in [(), *offs]}
    assert plain[()].warnings and not plain[("contacts",)].warnings
    for off, inv in plain.items():
        _assert_same(found[off], inv, str(off))


def test_flags_the_shared_stage_is_not_checked_under_take_the_plain_passes() -> None:
    model = _rich("", 0, int(_E.mjENBL_SLEEP))
    assert not mujoco_passes.shares_position_stage(model)


def _plain_rnea(model, names, q, qd, qdd) -> np.ndarray:
    """One pin.rnea per state, coordinates placed joint by joint: the plain loop."""
    where = pinocchio_model.layout(model)
    data = model.createData()
    v_index = [where[name].idx_v for name in names]
    out = np.empty_like(q)
    for k in range(len(q)):
        pin_q, pin_v, pin_a = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
        for j, name in enumerate(names):
            spot = where[name]
            if spot.nq == 2:
                pin_q[spot.idx_q : spot.idx_q + 2] = (np.cos(q[k, j]), np.sin(q[k, j]))
            else:
                pin_q[spot.idx_q] = q[k, j]
        pin_v[v_index], pin_a[v_index] = qd[k], qdd[k]
        out[k] = pin.rnea(model, data, pin_q, pin_v, pin_a)[v_index]
    return out


@pytest.mark.parametrize("robot", ["double_pendulum_continuous", "talos_reduced"])
def test_batched_rnea_is_the_per_state_loop_bit_for_bit(robot) -> None:
    model = pinocchio_model.load(erd.find(robot), fmt="urdf")
    model.armature[:] = np.linspace(0.01, 0.1, model.nv)  # something to zero
    # MuJoCo's order reversed: the columns are placed by name, not position.
    names = tuple(reversed(pinocchio_model.layout(model)))
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-3.0, 3.0, (200, len(names))) for _ in range(3))
    assert np.array_equal(
        pinocchio_model.rnea_by_name(model, names, q, qd, qdd),
        _plain_rnea(model, names, q, qd, qdd),
    )
    one = (q[:1], qd[:1], qdd[:1])  # eigenpy hands a one-column matrix back as 1-d
    assert np.array_equal(
        pinocchio_model.rnea_by_name(model, names, *one), _plain_rnea(model, names, *one)
    )
    edited = model.copy()
    edited.armature[:] = 0.0
    edited.gravity.linear = np.array([0.5, -1.0, -9.0])
    assert np.array_equal(
        pinocchio_model.rnea_by_name(
            model, names, q, qd, qdd, zero_armature=True, gravity=np.array([0.5, -1.0, -9.0])
        ),
        _plain_rnea(edited, names, q, qd, qdd),
    )
    assert model.armature[0] == 0.01 and model.gravity.linear[2] == -9.81, "model changed"


def test_an_absent_effect_switched_off_changes_no_number(tmp_path) -> None:
    # No contacts and no constraint rows on any state: the pair keeps the passes made
    # with them switched off under the keys without them; each must be the plain pass.
    path = tmp_path / "tendon.xml"
    path.write_text(
        '<mujoco><worldbody><body name="l1"><joint name="j1" axis="0 1 0" damping="0.2"/>'
        '<geom type="capsule" fromto="0 0 0 0.6 0 0" size="0.05" mass="1"/>'
        '<body name="l2" pos="0.6 0 0"><joint name="j2" axis="0 1 0"/>'
        '<geom type="capsule" fromto="0 0 0 0.6 0 0" size="0.05" mass="1"/>'
        "</body></body></worldbody></mujoco>"
    )
    mj_model, _ = mujoco_model.load(path)
    pin_model = pinocchio_model.load(path, fmt="mjcf")
    joints = mujoco_model.joints(mj_model)
    states = sample_states([sample_range(j) for j in joints], n=50, seed=0, qd_max=5.0,
                           qdd_max=20.0)  # fmt: skip
    pair = Pair(mj_model, pin_model, tuple(j.name for j in joints), states)
    assert pair.full.contact_states == 0 and pair.full.constraint_states == 0
    for off in [*PLANNED, *ALL_OFFS]:
        mj_off = tuple(e for e in off if e != "gravity")
        assert np.array_equal(
            pair.mujoco(off), mujoco_model.inverse(mj_model, *states, off=mj_off).tau
        ), off


def test_the_crosscheck_is_the_same_with_the_plain_passes(monkeypatch) -> None:
    # The whole result, verdict and every number, on a robot with contacts, limits and
    # damping, as the shared passes give it and as one plain pass per combination does.
    path = erd.find("talos_left_arm")
    fast = crosscheck.run(path, n=200, allow=("contacts", "damping"))
    monkeypatch.setattr(mujoco_passes, "shares_position_stage", lambda model: False)
    plain = crosscheck.run(path, n=200, allow=("contacts", "damping"))
    # Compared as JSON: the closed form's nan (not a two-link arm) is unequal to itself.
    assert dataclasses.replace(fast, environment=plain.environment).to_json() == plain.to_json()
    assert fast.plain.max > fast.bound, "a gap to attribute"
    # The self-contact count, fed by the shared as-loaded pass or by a collision pass of
    # its own, is in the JSON compared: the robot touches itself in every state.
    assert fast.cautions.self_contact_states == 200 and fast.cautions.self_contact_pair
