"""Cautions on a cross-checked model: what the numbers say about the model, not the libraries.

A caution informs; it does not change the verdict. Two are given, their bounds (and why)
in :mod:`validate.checks.tolerances`: the robot touching itself in most sampled states
(SELF_CONTACT_CAUTION), and contact or constraint joint forces far beyond what its
weight asks of its joints (CONTACT_FORCE_CAUTION).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from validate.checks import tolerances
from validate.crosscheck.attribution import Step, may_touch
from validate.engines import contacts


@dataclass(frozen=True)
class Cautions:
    """What the cautions measured, and their lines (empty: nothing to say).

    Attributes:
        self_contact_states: States in which two bodies of the robot touch.
        self_contact_pair: The pair touching most often ("" when none).
        contact_force: The largest joint force of the contacts or constraints: how much
            removing them alone moves MuJoCo's torques [N*m].
        weight_torque: Total mass x |g| x reach [N*m].
        lines: One line per caution.
    """

    self_contact_states: int
    self_contact_pair: str
    contact_force: float
    weight_torque: float
    lines: tuple[str, ...]


def self_contact_count(mj_model: Any, *, urdf: bool) -> contacts.SelfContactCount | None:
    """The counter the attribution's as-loaded pass feeds each state's contacts to
    (:class:`validate.crosscheck.attribution.Pair`'s `visit`); None where no state can
    have a contact (no two geoms, no flex)."""
    return contacts.SelfContactCount(mj_model, urdf=urdf) if may_touch(mj_model) else None


def cautions(
    mj_model: Any, n: int, count: contacts.SelfContactCount | None, steps: tuple[Step, ...]
) -> Cautions:
    """The cautions on the model MuJoCo compiled, over its n states, `count` having seen
    their contacts (None: no contact can be)."""
    touching = count.result() if count is not None else contacts.SelfContacts(0, "")
    force = max((s.torque for s in steps if s.effect in ("contacts", "constraints")), default=0.0)
    weight = contacts.weight_torque(mj_model)
    lines = []
    if touching.states > tolerances.SELF_CONTACT_CAUTION * n:
        lines.append(
            f"caution: the robot collides with itself in {touching.states} of {n} sampled "
            f"states (most often {touching.pair}): its links overlap over most of the joint "
            "range, so the torques as loaded carry contact forces in most states; check its "
            "collision geometry, or exclude the pair (<contact><exclude>)"
        )
    if force > tolerances.CONTACT_FORCE_CAUTION * weight:
        lines.append(
            f"caution: contact and constraint forces reach {force:.3g} N*m at the joints, "
            f"{force / weight if weight > 0 else float('inf'):.3g} x the robot's weight "
            f"torque ({weight:.3g} N*m, total mass x |g| x reach): the solver pushing apart "
            "links that interpenetrate in random states, not a load the robot meets"
        )
    return Cautions(touching.states, touching.pair, force, weight, tuple(lines))
