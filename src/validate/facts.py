"""What a compiled model says about the arm: plain numbers, no engine types.

The MuJoCo adapter fills a :class:`ModelFacts`; the model audit in :mod:`validate.checks`
compares it with the scenario.
"""

from __future__ import annotations

from dataclasses import dataclass

from validate.scenario import Arm


@dataclass(frozen=True)
class ModelFacts:
    """What the compiled model says about the arm, read at q = 0.

    Attributes:
        arm: l1 (joint 1 to joint 2), l2 (joint 2 to the end-effector site), m1 (mass
            moving with joint 1 alone), m2 (mass moving with joint 2), g (-gravity_y).
        gravity: The model's gravity vector in [m/s^2], shape (3,).
        hinge_axes: World joint axes, shape (2, 3).
        m1_offset: Distance of m1's centre of mass from joint 2 in [m].
        m2_offset: Distance of m2's centre of mass from the end-effector site in [m].
        max_inertia: Largest principal inertia of any moving body in [kg*m^2].
        damping, armature, frictionloss, stiffness: Per joint, shape (2,).
        limited: Joint limits active, per joint.
        contact_pairs: Whether contacts are enabled and some geom could collide.
        gear: First gear component per motor, shape (2,).
        gear_extra: Largest |gear[1:6]| over the motors (0 for a plain hinge motor).
        gain: Actuator gain per motor (1 for a plain motor), shape (2,).
        bias: Whether any actuator has a bias (position/velocity servo) term.
        ctrl_limited: Per motor, whether ctrlrange clamps the control.
        force_limited: Per motor, whether forcerange clamps the force.
        fluid: Largest of |density|, |viscosity| (fluid forces act when nonzero).
        timestep: The model's own timestep in [s].
        base: Position of joint 1 in the world at q = 0 [m], shape (3,).
        zero_angles: Directions of link 1 (joint 1 to joint 2) from +x, and of link 2
            (joint 2 to the site) from link 1, at q = 0 [rad]; the book's angles are 0 there.
        disabled: Names of the disable flags set that change the book's physics (gravity,
            actuation, ...).
        gravcomp: Largest |gravcomp| of a moving body (gravity compensation).
        actuator_dynamics: Whether any actuator has activation dynamics or a non-fixed gain.
        constraints: Equality constraints plus tendons plus explicit contact pairs.
    """

    arm: Arm
    gravity: tuple[float, float, float]
    hinge_axes: tuple[tuple[float, float, float], ...]
    m1_offset: float
    m2_offset: float
    max_inertia: float
    damping: tuple[float, ...]
    armature: tuple[float, ...]
    frictionloss: tuple[float, ...]
    stiffness: tuple[float, ...]
    limited: tuple[bool, ...]
    contact_pairs: bool
    gear: tuple[float, ...]
    gear_extra: float
    gain: tuple[float, ...]
    bias: bool
    ctrl_limited: tuple[bool, ...]
    force_limited: tuple[bool, ...]
    fluid: float
    timestep: float
    base: tuple[float, float, float]
    zero_angles: tuple[float, float]
    disabled: tuple[str, ...]
    gravcomp: float
    actuator_dynamics: bool
    constraints: int
