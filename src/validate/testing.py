"""Assertions for users' own test suites: their model, the harness's evidence.

    from validate.testing import assert_inverse_dynamics_agree

    def test_my_robot_inverse_dynamics():
        assert_inverse_dynamics_agree("models/my_robot.urdf", states=200, seed=0)

Each assertion raises AssertionError (what pytest reports as a failure) with one
message that names the largest gap, where it is and what explains it; bad input (a
missing file, an unknown effect) raises :class:`validate.errors.ValidateError`.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from validate import crosscheck, pipeline
from validate.checks import tolerances
from validate.checks.check import CROSSCHECK_ALLOWED_PREFIX
from validate.crosscheck import Crosscheck
from validate.crosscheck.attribution import removed
from validate.results import Results
from validate.task import modelgen
from validate.task.scenario import Scenario, load_file, load_named


def assert_inverse_dynamics_agree(
    model: str | Path,
    *,
    states: int = crosscheck.STATES,
    seed: int = 0,
    atol: float = tolerances.CROSSCHECK_ATOL,
    rtol: float | None = None,
    allow: tuple[str, ...] = (),
    qd_max: float = crosscheck.QD_MAX,
    qdd_max: float = crosscheck.QDD_MAX,
    against: str | Path | None = None,
) -> Crosscheck:
    """Asserts that MuJoCo's `mj_inverse` and Pinocchio's RNEA agree on an MJCF or URDF model.

    Agreement: on `states` seeded random states, |tau_MuJoCo - tau_RNEA| <= atol + rtol *
    max|tau_RNEA| for every joint, with the effects in `allow` switched off (the model
    means to have them; RNEA does not model them), and after every effect is switched
    off (the rigid-body dynamics both libraries read from the file).

    Args:
        model: Path of the MJCF or URDF file.
        states: Number of random states.
        seed: Seed of the random states.
        atol: Absolute bound [N*m].
        rtol: Relative bound, times the largest RNEA torque; None:
            tolerances.CROSSCHECK_RTOL (1e-9) for one file, CROSSCHECK_RTOL_WRITTEN
            (2e-5, six written digits) with `against`.
        allow: Effects the model is meant to have: any of crosscheck.EFFECTS
            ("contacts", "constraints", "gravcomp", "fluid", "damping", "springs",
            "armature", "gravity").
        qd_max: Joint speeds uniform in [-qd_max, qd_max] [rad/s].
        qdd_max: Joint accelerations uniform in [-qdd_max, qdd_max] [rad/s^2].
        against: A second file for Pinocchio (e.g. the URDF `model` was converted
            from): asserts the two files are the same robot.

    Returns:
        The cross-check, for further assertions.

    Raises:
        AssertionError: naming the largest gap, its joint and state, and its attribution.
    """
    result = crosscheck.run(
        Path(model), n=states, seed=seed, atol=atol, rtol=rtol, allow=tuple(allow),
        qd_max=qd_max, qdd_max=qdd_max, against=None if against is None else Path(against),
    )  # fmt: skip
    if not result.passed:
        raise AssertionError(_message(result))
    return result


def _message(r: Crosscheck) -> str:
    gap = r.allowed_gap if r.allowed_gap is not None else r.plain
    allowed = f" with {removed(r.allow)}" if r.allow else " as loaded"
    steps = "; ".join(
        f"{s.done} leaves {s.after.max:.3g} N*m (it moves the gap by "
        f"{max(s.moves_alone, s.moves_in_turn):.3g} N*m)"
        for s in r.steps
        if s.explains
    )
    lines = [
        f"mj_inverse and RNEA disagree on {r.model_path}{allowed}: largest gap "
        f"{gap.max:.3g} N*m at {gap.worst_joint}, state {gap.worst_state} of {r.n_states} "
        f"(seed {r.seed}); bound {r.bound:.3g} N*m",
        f"attribution: {steps or 'no switched effect explains any of it'}; "
        f"{r.remaining.max:.3g} N*m remains with everything off",
    ]
    unexplained = [e for e in r.explained_by if e not in (r.allow or ())]
    if unexplained and r.remaining.max <= r.bound:
        lines.append(f"if the model means to have them, pass allow={tuple(r.explained_by)!r}")
    # The first line already states the gap of the "mj_inverse vs RNEA" check.
    failed = [
        c for c in r.checks if not c.passed and not c.name.startswith(CROSSCHECK_ALLOWED_PREFIX)
    ]
    lines += [f"{c.name}: {c.value:.3g} > {c.tolerance:.3g} {c.unit}; {c.detail}" for c in failed]
    lines += [f"differs: {d.line()}" for d in r.differences[1:5]]
    return "\n".join(lines)


def assert_scenario_passes(
    scenario: str | Path | Scenario, *, model: str | Path | None = None
) -> Results:
    """Asserts that every check of a scenario passes (model audit, torques, tracking).

    Args:
        scenario: A shipped scenario's name, a TOML file, or a loaded Scenario.
        model: The MJCF arm; None generates it from the scenario's [arm] (in a
            temporary folder).

    Returns:
        The results, for further assertions.

    Raises:
        AssertionError: naming each failed check with its value, tolerance and detail.
    """
    if isinstance(scenario, Scenario):
        sc = scenario
    elif str(scenario).endswith(".toml") or Path(scenario).is_file():
        sc = load_file(scenario)
    else:
        sc = load_named(str(scenario))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(model) if model is not None else modelgen.write(sc, Path(folder) / "arm.xml")
        results = pipeline.run(sc, model_path=path)
    failed = [c for c in results.checks if not c.passed]
    if failed:
        raise AssertionError(
            f"scenario {sc.name!r} on {results.environment.model_path}: "
            + "; ".join(
                f"{c.name}: {c.value:.3g} > {c.tolerance:.3g} {c.unit} ({c.detail})" for c in failed
            )
        )
    return results
