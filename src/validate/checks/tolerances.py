"""Every tolerance of the harness, with the reason for its size beside it.

A tolerance is fixed before the run: from float64 round-off and the problem's own scales,
or from what the user declares they accept. Tests assert the checks at these same values.
"""

from __future__ import annotations

from validate.checks.check import Tolerance

ARM_PARAMETERS = Tolerance(
    1e-12,
    "relative",
    "model and scenario hold the same decimal literals, parsed to float64; MuJoCo's compile "
    "adds at most a few ulp (1e-16), and a real change of 1e-6 would still fail",
)
ASSUMPTIONS = Tolerance(0.0, "violations", "each assumption either holds or it does not")
# An assumption stated as "zero" is judged at this absolute bound: float64 round-off of
# quantities of order 1 (unit axis components, angles in rad, gear and gain ratios).
EXACT_ATOL = 1e-12
# A point is "at" another (a mass at joint 2 or at the end effector, joint 1 at the
# origin) within this share of the arm's reach l1 + l2: positions of size l carry
# float64 round-off of a few eps l (eps = 2.2e-16) through MuJoCo's compile, at any length
# scale; a mass 1e-9 of the reach off its point already moves M and G by ~1e-9.
POSITION_RTOL = 1e-12
# The book's masses are points; MuJoCo needs an inertia on each moving body, and a body
# of mass m with inertia I about its own centre adds I alpha to the torques beside the
# point masses' m l^2 alpha. A "point mass" may therefore have I <= 1e-11 m l^2, with l
# the arm's shorter link (the smallest lever of any of its masses): relative to the
# inertial torques that is 1e-11 per body at any mass and length scale, a hundred times
# under the identification check's 1e-9, and on Example 3A (m l^2 ~ 2 to 5 kg*m^2,
# |alpha| < 6.5 rad/s^2) under 5e-10 N*m, below the torque cross-check's 1e-9 N*m. The
# generated models carry 1e-12 m l^2 rounded down to a power of ten, ten times under it.
PSEUDO_INERTIA_MAX = 1e-11
IDENTIFICATION = Tolerance(
    1e-9,
    "relative",
    "the identified arm's M and G by (3.14)/(3.21) against MuJoCo's, relative to the largest "
    "entry of each: float64 round-off through either is ~1e-15 of it, and pseudo-inertias "
    "the point-mass limit admits add at most 1e-11 of m l^2 per body; a mass off its point "
    "by 1e-6 of the arm's length, an armature, gravity not along -y or a turned zero angle "
    "changes them by far more",
)
# float64 round-off of one evaluation of the dynamics on one state: each floating-point
# operation is off by at most eps of the magnitude it handles (Higham's gamma_n: n
# operations, n eps), so a result of n operations on numbers up to X is off by about
# n eps X at most. Each computation compared here -- (3.14)/(3.21), Pinocchio's RNEA and
# CRBA, MuJoCo's mj_inverse, mj_forward and qM for two links -- takes fewer than this
# many operations per state; roundoff_floor's ten-fold margin is kept, one operation a step.
DYNAMICS_OPERATIONS = 1000


def dynamics_roundoff(scale: float, condition: float = 1.0) -> float:
    """The round-off bound of one two-link dynamics evaluation (the unit of `scale`).

    Args:
        scale: The largest magnitude the computation handles (e.g. max |tau| [N*m]).
        condition: How much the computation may amplify round-off: cond(M) when M is
            solved with, 1 otherwise.
    """
    return roundoff_floor(condition * scale, DYNAMICS_OPERATIONS)


# Torques [N*m] below this are not told apart from zero: a floor for torques that nearly
# vanish, which also holds the 1e-12 kg*m^2 pseudo-inertias the shipped and generated
# models put on each point mass (MuJoCo needs them; they add I1 alpha1 + I2 (alpha1 +
# alpha2) to tau1, which the closed form lacks: under 1e-9 N*m while |alpha| < 300 rad/s^2).
TORQUE_ATOL = 1e-9
# The same for the mass matrix [kg*m^2]: the pseudo-inertias add I1 + I2 = 2e-12 kg*m^2 to
# M11 in both engines; 1e-10 times |alpha| < 10 rad/s^2 stays below TORQUE_ATOL.
MASS_ATOL = 1e-10


def floor_plus_roundoff(
    atol: float, scale: float, unit: str, what: str, why: str, condition: float = 1.0
) -> Tolerance:
    """atol + round-off of one dynamics evaluation on `scale` [`unit`] (amplified by
    `condition` where M is solved with): the bound of every comparison of two computations
    of one quantity; its reason gives the formula with its numbers, then `why`."""
    cond = f" x cond(M) {condition:.3g}" if condition != 1.0 else ""
    value = atol + dynamics_roundoff(scale, condition)
    formula = (
        f"{atol:g} {unit} + {ROUNDOFF_STEPS_FACTOR:g} x {DYNAMICS_OPERATIONS} operations x "
        f"eps{cond} x {what} {scale:.4g} {unit} = {value:.3g} {unit}"
    )
    return Tolerance(value, unit, f"{formula}: {why}")


def torque_tolerance(scale: float) -> Tolerance:
    """The torque cross-check's bound [N*m] on torques whose parts reach `scale` [N*m]."""
    return floor_plus_roundoff(
        TORQUE_ATOL,
        scale,
        "N*m",
        "the largest torque or torque part",
        "float64 round-off of each computation, with ten times its margin, above a floor that "
        "holds the shipped models' 1e-12 kg*m^2 pseudo-inertias; an effect one computation has "
        "and another lacks (damping, armature, a pseudo-inertia that matters, a mass off its "
        "point) moves the torques by more",
    )


# What the user accepts of the simulated end effector's distance from the commanded point,
# unless the scenario declares its own ([checks] tracking_tolerance) [m per m of path].
TRACKING_PER_METRE = 1e-6


def tracking_tolerance(declared: float | None, length: float) -> Tolerance:
    """The tracking error [m] the user accepts: declared, or 1e-6 m per metre of path."""
    if declared is not None:
        return Tolerance(
            declared,
            "m",
            "the scenario's [checks] tracking_tolerance: what its author accepts at its dt, "
            "whatever the dt (the bound does not grow with it)",
        )
    return Tolerance(
        TRACKING_PER_METRE * length,
        "m",
        f"what the harness accepts unless the scenario declares [checks] tracking_tolerance: "
        f"{TRACKING_PER_METRE:g} m per metre of path ({length:.4g} m here), at any dt; a "
        "simulator error that small is far below what the book's point-mass model leaves out",
    )


def track_tolerance(declared: float | None, reach: float) -> Tolerance:
    """`track`'s tracking bound [m]: declared, or 1e-6 m per metre of the robot's reach."""
    if declared is not None:
        return tracking_tolerance(declared, reach)
    return Tolerance(
        TRACKING_PER_METRE * reach,
        "m",
        f"what the harness accepts unless the task declares tracking_tolerance: "
        f"{TRACKING_PER_METRE:g} m per metre of the robot's reach ({reach:.4g} m, its longest "
        "chain of written offsets), at any dt: the book's share, of the size a frame's error "
        "scales with (a joint's error moves the frame by it times a lever up to the reach)",
    )


# Solution verification (Roache's grid-convergence index, ASME V&V 20): the run repeated
# at dt/2 and dt/4. An error of the integrator's alone falls by 2^p a halving and vanishes
# under Richardson extrapolation, up to the next order's share of it, which shrinks as
# O(dt); an error of the model's physics stays whole. The extrapolated error must be
# below this share of the error at dt (or at round-off).
EXTRAPOLATION_SHARE = 0.1
# float64 round-off in a quantity of scale X after N steps: at most about N eps X; ten times
# that is the floor below which differences between the runs are noise, not truncation.
ROUNDOFF_STEPS_FACTOR = 10.0
EPS = 2.220446049250313e-16


def roundoff_floor(scale: float, steps: int) -> float:
    """The round-off floor of a quantity of size `scale` after `steps` steps (its unit)."""
    return ROUNDOFF_STEPS_FACTOR * steps * EPS * scale


def open_loop_floor(scale: float, steps: int, growth: float) -> Tolerance:
    """The round-off floor [m] of an open-loop run's positions, grown by the task.

    Each step rounds the state (eps of positions up to X), 10 N eps X over N steps
    (:func:`roundoff_floor`); open loop nothing pulls a perturbation back, so one made at
    any time grows by at most `growth` by the end
    (:func:`validate.checks.conditioning.growth`). Below this no run's error can be told
    from round-off, and a bound below it is one no float64 run can be held to. Made of
    dimensionless factors and X: the same share of the arm's size at every scale.

    Args:
        scale: X, the largest of the path's coordinates and the arm's reach [m].
        steps: The run's steps N.
        growth: The open-loop growth of a perturbation over the move.
    """
    floor = roundoff_floor(scale, steps)
    return Tolerance(
        growth * floor,
        "m",
        f"float64's round-off floor {ROUNDOFF_STEPS_FACTOR:g} N eps X = {floor:.3g} m of "
        f"N = {steps} steps on positions up to X = {scale:.4g} m (the path's coordinates "
        f"and the arm's reach), grown x{growth:.3g} open loop (exp(sqrt(g / (l1 + l2)) T), "
        f"an inverted pendulum of the arm's reach) = {growth * floor:.3g} m",
    )


ORDER = Tolerance(
    0.15,
    "order",
    "an integrator of order p shows p plus a share of the next order that shrinks with dt; "
    "0.15 accepts that share in the asymptotic range, and a method one order off (a torque "
    "held at the step's start, Euler called RK4) misses by at least 0.85",
)


def extrapolation_tolerance(error_at_dt: float, floor: float, unit: str) -> Tolerance:
    """What may remain of an error after Richardson extrapolation to dt -> 0."""
    bound = max(EXTRAPOLATION_SHARE * error_at_dt, floor)
    return Tolerance(
        bound,
        unit,
        f"an error of the integrator's alone vanishes as dt -> 0 up to the next order's "
        f"share, so at most {EXTRAPOLATION_SHARE:g} of the error at dt ({error_at_dt:.3g} "
        f"{unit}) or the round-off floor {floor:.3g} {unit} may remain; an error of the "
        "model's physics stays whole",
    )


WARNINGS = Tolerance(0.0, "warnings", "MuJoCo warns only when something went wrong")
STABLE = Tolerance(
    0.0,
    "runs",
    "a run that MuJoCo reset (its state NaN, infinite or above mjMAXVAL) or that left "
    "non-finite states is not the run asked for, at any dt, mass or length: none may be",
)


# What the user accepts of the energy balance's residual |E(t) - E(0) - W(t)|: a millionth
# of the work exchanged (as the tracking tolerance accepts a millionth of the path per
# metre), plus the round-off floor of the running sum.
ENERGY_RTOL = 1e-6


def energy_tolerance(scale: float, steps: int, energy_scale: float = 0.0) -> Tolerance:
    """The energy-balance bound [J] for a run of `steps` steps exchanging up to `scale` J.

    Args:
        scale: The largest work exchanged, max |W| [J]: what the harness accepts is a
            share of it.
        steps: The run's steps N.
        energy_scale: The energies' own magnitude along the path [J]
            (:func:`validate.checks.conditioning.energy_scale`): E(t) - E(0) is a
            difference of terms that large, so their round-off, not the work's, sets the
            floor when it is the larger (a 1 um move of the book's arm exchanges 6e-5 J of
            energies of 15 J).
    """
    floor = roundoff_floor(max(scale, energy_scale), steps)
    of = f"the round-off floor {floor:.3g} J of {steps} steps"
    if energy_scale > scale:
        of += f" on energies up to {energy_scale:.4g} J (kinetic + |potential| terms)"
    return energy_bound(scale, floor, of)


def energy_bound(scale: float, floor: float, of_floor: str) -> Tolerance:
    """ENERGY_RTOL of the largest work `scale` [J] plus a round-off `floor` [J], which
    `of_floor` states for the reason (float64's here, float32's in tolerances_float32)."""
    return Tolerance(
        ENERGY_RTOL * scale + floor,
        "J",
        f"what the harness accepts: {ENERGY_RTOL:g} of the largest work exchanged, max|W| = "
        f"{scale:.4g} J, plus {of_floor}; the same at "
        "any dt (whether the residual is the integrator's is the solution verification's "
        "question)",
    )


# What the continuous-time runs (torque at each RK4 stage's own time) may leave at 1/1000
# of the study's time unit, T/1000 unless gravity makes the move slow (1 ms for Example
# 3A) [m per m of path]. A move of duration T leaves about
# L (dt/T)^p at order p: at dt/T = 1e-3, 1e-12 L at fourth order and 1e-6 L at second (a
# torque held over the step), whatever T; the bound sits between them, three decades from
# each, as the tracking default (TRACKING_PER_METRE) sits at second order.
CONTINUOUS_TIME_PER_METRE = 1e-9


# RK4 matches the Taylor series of the solution through h^4: the first term a step leaves
# is of the size h^5 |theta^(5)| / 5!, so over the T / h steps of a move the joint angles
# carry up to T h^4 max|theta^(5)| / 120, and the end effector (l1 + l2) times that
# (continuous_time_truncation). It is the task's own scale, fixed before the run from the
# commanded joint motion; on the shipped tasks and the book's arm near its base the
# measured error is 0.01 to 0.25 of it. Where it exceeds the per-metre bound (a path near
# the base, where the folded elbow's angles change fast) it is the bound: a second-order
# run leaves about (dt/T)^-2 = 1e6 times more than a fourth-order one, so it still fails.
TAYLOR_FIFTH = 120.0


def continuous_time_tolerance(
    length: float, position_scale: float, steps: int, truncation: float = 0.0
) -> Tolerance:
    """The continuous-time runs' bound [m] at 1/1000 of the study's time unit (T/1000
    unless the move is slow under gravity: :func:`validate.checks.convergence.time_unit`).

    Args:
        length: The path's length L [m].
        position_scale: The largest coordinate of the path [m] (of its round-off).
        steps: How many steps that run takes (1000 for Example 3A).
        truncation: The task's a-priori fourth-order error at that step [m]
            (:func:`validate.checks.convergence.continuous_time_truncation`); it replaces
            the per-metre share where it is larger (0: the per-metre share alone).
    """
    floor = roundoff_floor(position_scale, steps)
    per_metre = CONTINUOUS_TIME_PER_METRE * length
    if truncation > per_metre:
        return Tolerance(
            truncation + floor,
            "m",
            f"the task's fourth-order truncation (l1 + l2) T h^4 max|theta^(5)| / 5! = "
            f"{truncation:.3g} m (RK4's first Taylor term left, h^5 |theta^(5)| / 120 a "
            f"step, over the {steps} steps, at the end effector), above the "
            f"{CONTINUOUS_TIME_PER_METRE:g} m per metre of path ({per_metre:.3g} m), plus the "
            f"round-off floor {floor:.3g} m of {steps} steps on coordinates up to "
            f"{position_scale:.4g} m = {truncation + floor:.3g} m: fixed from the commanded "
            "joint motion before the run; a second-order run (torques held at midpoints) "
            "leaves about (T/h)^2 = 1e6 times a fourth-order one",
        )
    return Tolerance(
        per_metre + floor,
        "m",
        f"{CONTINUOUS_TIME_PER_METRE:g} m per metre of path ({length:.4g} m here) plus the "
        f"round-off floor {floor:.3g} m of {steps} steps on coordinates up to "
        f"{position_scale:.4g} m = {per_metre + floor:.3g} m: a "
        "fourth-order run leaves about L (dt/T)^4 at dt/T = 1e-3, 1e-12 L for a move of any "
        "duration T, a second-order one (torques held at midpoints) L (dt/T)^2, 1e-6 L; the "
        "bound sits three decades from each",
    )


# The cross-check of any model (`python -m validate crosscheck`): its agreement bound is
# CROSSCHECK_ATOL + rtol * max|tau_RNEA|. Round-off through two recursive algorithms is
# ~1e-15 of the torques; 1e-9 relative leaves five orders of margin, and a 1e-6 relative
# error in any mass, length or inertia exceeds it. The absolute part is a floor for models
# whose torques nearly vanish.
CROSSCHECK_ATOL = 1e-9  # [N*m]
CROSSCHECK_RTOL = 1e-9
# Two files (`--against`): a converter writes numbers to 6 significant digits (MuJoCo's
# compiler writes %g), each off by up to half a unit of the 6th digit, 5e-6 of itself. A
# torque's terms are products of up to four written numbers (a mass or an inertia, two
# lengths, an orientation), so each is off by up to 4 x 5e-6 = 2e-5 of itself.
DIGITS_WRITTEN = 6
CROSSCHECK_RTOL_WRITTEN = 4 * 0.5 * 10.0 ** (1 - DIGITS_WRITTEN)


def crosscheck_tolerance(atol: float, rtol: float, scale: float, *, two_files: bool) -> Tolerance:
    """The cross-check's bound [N*m]: atol + rtol x the largest RNEA torque `scale`.

    The reason names the default the rtol is (CROSSCHECK_RTOL for one file,
    CROSSCHECK_RTOL_WRITTEN for two), or says it is the user's (`--rtol`).
    """
    if two_files and rtol == CROSSCHECK_RTOL_WRITTEN:
        why = (
            f"two files: a converter writes {DIGITS_WRITTEN} significant digits, each number "
            "off by up to 5e-6 of itself; a torque's terms are products of up to four of "
            "them (2e-5); a 1 % change of a mass or a dropped inertia rotation exceeds it"
        )
    elif rtol == CROSSCHECK_RTOL:
        why = (
            "round-off through two recursive algorithms is ~1e-15 relative; a 1e-6 relative "
            "error in a mass, length or inertia exceeds it"
        )
    else:
        why = "the rtol given (--rtol): what the user accepts"
    return Tolerance(
        atol + rtol * scale,
        "N*m",
        f"atol {atol:g} N*m + rtol {rtol:g} x the largest RNEA torque {scale:.3g} N*m: {why}",
    )


# The cross-check's cautions (they inform; they never change the verdict). Self-collision
# in more than half the sampled states: the model's links overlap in most of its joint
# range (collision geometry too large, or a pair the model should exclude), so the
# as-loaded torques are mostly contact forces. Contact or constraint joint forces beyond
# 100 x the robot's weight torque (total mass x |g| x reach): actuators are sized a few
# times over what gravity asks; two orders beyond is the solver pushing apart links
# that interpenetrate in a random state, not a load the robot meets.
SELF_CONTACT_CAUTION = 0.5  # fraction of the states
CONTACT_FORCE_CAUTION = 100.0  # x the weight torque
# A URDF inertia's principal moments (numpy's eigvalsh, a backward-stable solver: its
# eigenvalues are exact to a few eps x the largest) judged positive and A + B >= C within
# 64 eps of the largest moment: a thin plate's A + B = C, written exactly, computes
# 5.55e-17 short; a real defect (pr2's 0.008 of 0.01 kg*m^2) is 10^13 times more.
INERTIA_ROUNDOFF_RTOL = 64 * 2.0**-52
