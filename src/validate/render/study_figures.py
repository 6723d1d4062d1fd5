"""Figures of the verification depth: the convergence study and the energy balance.

Like :mod:`validate.render.run_figures`, each function draws from the Results alone and returns
an SvgFigure with a stable id; run_figures.FIGURES lists them in page order.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from validate.checks.check import Check, CheckId, find
from validate.render.figures import (
    TOLERANCE,
    SvgFigure,
    drawn,
    line,
    mark_switches,
    sci,
)
from validate.render.svgplot import Plot
from validate.results import Results

if TYPE_CHECKING:  # the type only: the report computes nothing
    from validate.checks.study import ConvergenceStudy

# One colour, marker, marker size and line style per variant, in convergence.VARIANTS
# order (colour-blind safe). Variants that coincide (Euler and implicitfast without
# damping; the two stage-torque RK4s) are told apart by size: the larger marker is drawn
# first, the smaller inside it, and the second line dashed over the first.
_VARIANT_STYLE: dict[str, tuple[str, str, float, Any]] = {
    "euler": ("#E69F00", "o", 11.0, "-"),
    "implicitfast": ("#56B4E9", "s", 5.0, (0, (4, 2))),
    "rk4_start": ("#D55E00", "v", 6.0, "-"),
    "rk4_midpoint": ("#CC79A7", "D", 6.0, "-"),
    "rk4_mjcb_control": ("#009E73", "^", 9.0, "-"),
    "reference_rk4": ("#0072B2", "x", 5.0, (0, (4, 2))),
}
_REFERENCE: dict[str, Any] = {"color": "#999999", "lw": 1.0, "ls": (0, (5, 3)), "zorder": 1}
_FLOOR: dict[str, Any] = {"color": "#999999", "lw": 0.9, "ls": ":", "zorder": 0}
_LEGEND_RIGHT: dict[str, Any] = {"loc": "center left", "bbox_to_anchor": (1.02, 0.5)}
_MS = 1e3  # [s] -> [ms], for people
_OFFSET = 0.2


def convergence_figure(results: Results) -> SvgFigure:
    """The run's quick study (or "Not run.")."""
    return study_figure(results.convergence, results.checks, results.settings.scenario)


def study_figure(
    study: ConvergenceStudy | None, checks: tuple[Check, ...], scenario: str | None
) -> SvgFigure:
    """Error vs dt with reference slopes: a run's quick study of `scenario`, or, with
    `scenario` None, the full study of `python -m validate convergence` (its page)."""
    fig_id = "fig-convergence"
    fig = Plot(10.0, 4.6, right=4.1, top=0.3)
    (ax,) = fig.subplots()
    if study is None:
        ax.set_axis_off()
        return drawn(fig_id, fig, title="Convergence study", caption="Not run.")
    dts = np.array(study.dts) * _MS
    anchors: dict[int, tuple[float, float]] = {}
    for k, run in enumerate(study.results):
        v = run.variant
        color, marker, ms, ls = _VARIANT_STYLE.get(v.key, ("#555555", "o", 6.0, "-"))
        z = 3 + 0.1 * k  # each variant's markers over the ones before it
        errors = np.array(run.errors, dtype=float)
        fitted = np.array(run.fitted, dtype=bool)
        order = run.observed_order
        label = f"{v.label}: {f'{order:.2f}' if np.isfinite(order) else 'not fitted'}"
        ax.plot(dts, errors, color=color, lw=1.2, ls=ls, zorder=2 + 0.1 * k)
        ax.plot(dts[fitted], errors[fitted], marker, color=color, ms=ms, zorder=z, label=label)
        ax.plot(dts[~fitted], errors[~fitted], marker, color=color, ms=ms, mfc="white", zorder=z)
        if fitted.any():
            anchors.setdefault(v.expected_order, (dts[0], errors[0]))
    # Reference slopes beside (a factor _OFFSET under) the largest step of the first
    # variant expecting each order, so they do not hide the data they are compared with.
    span = np.array([dts.min(), dts.max()])
    for order, (x0, y0) in sorted(anchors.items()):
        ref = _OFFSET * y0 * (span / x0) ** order
        ax.plot(span, ref, **_REFERENCE)
        ax.annotate(f"slope {order}", (span[0], ref[0]), xytext=(4, -2),
                    textcoords="offset points", fontsize=9, color="#777777",
                    va="top")  # fmt: skip
    if study.fit_floors_m:  # MuJoCo Warp: each run's own float32 floor
        ax.plot(dts, study.fit_floors_m, **_FLOOR, label="float32 floor of each run")
    else:
        floor = study.roundoff_floor_m
        ax.axhline(floor, **_FLOOR, label=f"round-off floor {sci(floor)} m")
    # Made only where the continuous-time runs ran (on MuJoCo C, not on Warp).
    accuracy = next((c for c in checks if c.name == CheckId.CONTINUOUS_TIME), None)
    if accuracy is not None:
        ax.plot([study.accuracy_dt * _MS], [accuracy.tolerance], "_", ms=22, mew=2,
                color=TOLERANCE["color"],
                label=f"{study.accuracy_dt * _MS:.4g} ms bound, continuous time: "
                f"{sci(accuracy.tolerance)} m")  # fmt: skip
    ax.set_xscale("log")
    ax.set_xticks(dts, [f"{x:g}" for x in dts])
    ax.set_yscale("log")
    ax.set_xlabel("timestep dt [ms]")
    ax.set_ylabel("max end-effector error [m]")
    ax.set_title("Error vs timestep, log–log; legend: observed order")
    ax.legend(**_LEGEND_RIGHT, fontsize=9)
    floor_said = "its run's float32 floor" if study.fit_floors_m else "the round-off floor"
    caption = (
        "The largest distance of the simulated end effector from the commanded point, "
        "for each way of simulating the path, at each timestep; the observed order is "
        "the least-squares slope over the filled markers (open ones are not fitted: at or "
        f"below {floor_said}, or a coarse step that only the fourth-order fits use). "
        + (f"Dashed: reference slopes {_and(sorted(anchors))}. " if anchors else "")
        + _coincide_note(study)
        + (f"The stage-torque runs are {study.not_run_reason}. " if study.not_run else "")
        + f"{study.explanation} {_full_study(scenario, study)}"
    )
    return drawn(fig_id, fig, title="Convergence study", caption=caption)


def _full_study(scenario: str | None, study: ConvergenceStudy) -> str:
    """Where the full study is: `convergence` studies Example 3A alone, on this engine too."""
    command = "python -m validate convergence" + (
        " --engine warp" if study.engine == "warp" else ""
    )
    if scenario is None:
        finest = min(study.dts) * _MS
        return f"This is the full study of Example 3A ({command}), down to {finest:g} ms."
    if scenario == "example3a":
        return f"The full study of Example 3A, down to 0.25 ms, is the command {command}."
    return (
        f"This is the run's own quick study of {scenario}, at the timesteps "
        f"drawn; the full study, down to 0.25 ms, is Example 3A's alone: {command}."
    )


def _and(items: list[int]) -> str:
    """[1, 2, 4] as '1, 2 and 4'."""
    words = [str(x) for x in items]
    return words[0] if len(words) == 1 else f"{', '.join(words[:-1])} and {words[-1]}"


def energy_figure(results: Results) -> SvgFigure:
    fig_id = "fig-energy"
    balance = results.energy
    fig = Plot(10.0, 5.2, right=2.6, top=0.3, hspace=0.5)
    top, bottom = fig.subplots(2, 1, sharex=True)
    if balance is None:
        top.set_axis_off()
        bottom.set_axis_off()
        return drawn(fig_id, fig, title="Energy balance", caption="Not run.")
    # The rows of the JSON, each series' extremes among them.
    rows = {name: v[balance.decimation().index] for name, v in balance.arrays().items()}
    t = rows["t"]
    point_mass = rows["kinetic"] + rows["potential"]
    mujoco = rows["mujoco_kinetic"] + rows["mujoco_potential"]
    line(top, t, rows["work"], color="#000000", lw=3.0, alpha=0.35, label="work ∫τ·ω dt")
    line(top, t, point_mass - point_mass[0], color="#0072B2", lw=1.4,
         label="ΔE, point-mass formulas")  # fmt: skip
    line(top, t, mujoco - mujoco[0], color="#009E73", lw=1.4, ls=(0, (1, 2)),
         label="ΔE, MuJoCo (mjENBL_ENERGY)")  # fmt: skip
    for ax in (top, bottom):
        mark_switches(ax, results.settings.switch_times)
    top.set_ylabel("energy [J]")
    top.set_title("Work of the joint torques and the change of K + V")
    top.legend(**_LEGEND_RIGHT)
    residuals = (
        (rows["residual_point_mass"], "#0072B2", "point-mass"),
        (rows["residual_mujoco"], "#009E73", "MuJoCo"),
    )
    for residual, color, label in residuals:
        line(bottom, t, np.abs(residual), color=color, lw=1.2, label=label)
    # Both energy checks share one bound.
    bound = find(results.checks, CheckId.ENERGY_MUJOCO)
    bottom.axhline(bound.tolerance, **TOLERANCE, label="tolerance")
    bottom.set_yscale("log")
    bottom.set_ylabel("|ΔE − W| [J]")
    bottom.set_xlabel("t [s]")
    bottom.set_title("The balance's residual")
    bottom.legend(**_LEGEND_RIGHT)
    caption = (
        "Top: the work done by the joint torques since t = 0 (each held torque times "
        "its step's change of angle, exact for a held torque) and the change of kinetic "
        "plus potential energy, by the book's point-mass formulas (the scenario's "
        "parameters) and by MuJoCo: the three must coincide. Bottom, on a log scale: "
        f"what is left (max {sci(float(np.abs(balance.residual_mujoco).max()))} J), "
        + (
            f"under the tolerance (red dashed): {_residual_is(results)}. "
            if bound is not None and bound.passed
            else "above the tolerance (red dashed): energy is not conserved in this run. "
        )
        + "A residual that grows steadily means energy appears or vanishes: "
        "damping, friction, contacts, a first-order integrator; one in the point-mass "
        "curve alone means the model's masses, lengths or g are not the scenario's."
    )
    return drawn(fig_id, fig, title="Energy balance", caption=caption)


def _residual_is(results: Results) -> str:
    """What a residual under its tolerance is: on MuJoCo Warp, float32's floor when its
    reruns differ by no more than it (MuJoCo's residual's solution verification)."""
    refinements = results.energy.refinements if results.energy else ()
    if results.settings.precision == "float32" and refinements and refinements[0].at_roundoff:
        return (
            "float32's round-off (the runs at dt, dt/2 and dt/4 differ by no more than its "
            f"floor, {sci(refinements[0].floor)} J: MuJoCo Warp's state is float32), not the "
            "integrator's"
        )
    return "for RK4, its fourth-order error"


def _coincide_note(study: ConvergenceStudy) -> str:
    """Says that Euler and implicitfast coincide, only where they do (no damping)."""
    errors = {
        r.variant.integrator: r.errors
        for r in study.results
        if r.variant.integrator in ("euler", "implicitfast")
    }
    if len(errors) == 2 and np.allclose(errors["euler"], errors["implicitfast"], rtol=1e-6, atol=0):
        return (
            "Euler and implicitfast coincide: without damping, implicitfast has nothing to "
            "treat implicitly. "
        )
    return ""
