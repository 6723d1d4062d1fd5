"""The report's figures, each drawn from a run's results alone (no physics here).

Each `*_figure` function takes the Results and returns an SvgFigure with a stable id;
FIGURES lists them in page order. To add a figure, write one more function and add it
to FIGURES.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from validate.checks.check import CheckId, find
from validate.render import animation, study_figures
from validate.render.figures import (
    ANALYTIC,
    JOINTS,
    MUJOCO,
    PARTS,
    RNEA,
    TOLERANCE,
    SvgFigure,
    drawn,
    line,
    mark_crossing,
    mark_switches,
    plot_indices,
    sci,
)
from validate.render.svgplot import Plot
from validate.results import Results

_DEG = 180.0 / np.pi
_UM = 1e6  # [m] -> [µm], for people
# Instants of the stroboscopic drawing, as fractions of the run.
_STROBE = (0.0, 0.25, 0.5, 0.75, 1.0)
# Legends sit to the right of the panels, clear of the data.
_LEGEND_RIGHT: dict[str, Any] = {"loc": "center left", "bbox_to_anchor": (1.02, 0.5)}


def switch_times(results: Results) -> tuple[float, ...]:
    """Times [s] at which the profile's acceleration jumps."""
    return results.settings.switch_times


def path_figure(results: Results) -> SvgFigure:
    fig_id = "fig-path"
    s = results.series.decimated()  # the rows of the JSON
    # The rows nearest each fraction of the run (the decimated rows are not evenly spaced).
    when = s.t[0] + np.array(_STROBE) * (s.t[-1] - s.t[0])
    strobe = sorted({int(np.argmin(np.abs(s.t - w))) for w in when})
    along = np.linalg.norm(s.p_cmd - s.p_cmd[0], axis=1)  # distance along the straight line
    keep, keep_cross = plot_indices(s.p_sim), plot_indices(s.cross_track)
    fig = Plot(10.0, 4.4, left=0.7, top=0.3, wspace=0.3)
    left, right = fig.subplots(1, 2, width_ratios=(2.2, 1.0))
    # Time labels sit beside the path, on the side away from the base.
    ends = s.p_cmd[-1] - s.p_cmd[0]
    normal = np.array([-ends[1], ends[0]]) / max(float(np.linalg.norm(ends)), 1e-300)
    if normal @ (s.p_cmd[0] + s.p_cmd[-1]) < 0:
        normal = -normal
    placement: dict[str, Any] = {
        "xytext": tuple(10.0 * normal),
        "ha": "left" if normal[0] > 0.3 else "right" if normal[0] < -0.3 else "center",
        "va": "bottom" if normal[1] > 0.3 else "top" if normal[1] < -0.3 else "center",
    }
    for j, k in enumerate(strobe):
        shade = str(0.72 - 0.5 * j / max(1, len(strobe) - 1))
        xs = [0.0, s.p_elbow[k, 0], s.p_cmd[k, 0]]
        ys = [0.0, s.p_elbow[k, 1], s.p_cmd[k, 1]]
        left.plot(xs, ys, color=shade, lw=2.0, solid_capstyle="round", zorder=2,
                  label="arm: links, m1, m2" if j == len(strobe) - 1 else None)  # fmt: skip
        left.plot(xs[1:], ys[1:], "o", color=shade, ms=7, mec="white", mew=1.0, zorder=3)
        left.annotate(f"{s.t[k]:.2f} s", (xs[2], ys[2]), textcoords="offset points",
                      fontsize=9, color="#444444", **placement)  # fmt: skip
    left.plot([0.0], [0.0], "s", color="#222222", ms=8, zorder=4, label="joint 1 (base)")
    left.plot(s.p_cmd[:, 0], s.p_cmd[:, 1], color="#bbbbbb", lw=7, solid_capstyle="butt",
              zorder=1, label="commanded path")  # fmt: skip
    left.plot(s.p_sim[keep, 0], s.p_sim[keep, 1], color="#000000", lw=1.1, zorder=5,
              label="simulated end effector")  # fmt: skip
    left.margins(0.08)  # room for the time labels
    left.set_aspect("equal", adjustable="datalim")
    left.set_xlabel("x [m]")
    left.set_ylabel("y [m]")
    left.set_title("The arm and the end-effector path")
    left.legend(loc="best")

    right.axvline(0.0, color="#999999", lw=1.5, zorder=1)
    right.plot(s.cross_track[keep_cross] * _UM, along[keep_cross], color="#000000", lw=1.1,
               zorder=5)  # fmt: skip
    right.set_xlabel("cross-track error [µm]")
    right.set_ylabel("distance along the path [m]")
    right.set_title("Across the path, magnified")
    bound = max(1.5 * float(np.nanmax(np.abs(s.cross_track))) * _UM, 1e-6)
    right.set_xlim(-bound, bound)
    t = results.tracking
    caption = (
        f"The arm at t = {', '.join(f'{s.t[k]:.2f}' for k in strobe)} s (lighter is "
        "earlier): links from the base to joint 2 (mass m1) and on to the end effector "
        "(mass m2). The simulated end effector (black) should stay on the commanded "
        "straight line (grey band); at this scale a good run cannot be told apart from "
        "it. The right panel magnifies the distance across the line (at most "
        f"{sci(t.max_cross_track_m * _UM)} µm in this run): look for a path that bows "
        "or drifts off the line."
    )
    return drawn(fig_id, fig, title="Path in the x–y plane", caption=caption)


def tracking_figure(results: Results) -> SvgFigure:
    fig_id = "fig-tracking"
    s = results.series.decimated()  # the rows of the JSON
    worst = int(np.nanargmax(s.error))
    tol = find(results.checks, CheckId.TRACKING).tolerance
    fig = Plot(10.0, 3.6, right=2.1, top=0.15)
    (ax,) = fig.subplots()
    ax.set_yscale("log")
    # Components first and wider, so that where one of them is the whole error it
    # still shows beside the norm drawn over it.
    line(ax, s.t, np.abs(s.along_track), color="#E69F00", lw=2.6, label="|along-track|")
    line(ax, s.t, np.abs(s.cross_track), color="#CC79A7", lw=2.6, label="|cross-track|")
    line(ax, s.t, s.error, color="#000000", lw=1.2, label="norm")
    ax.axhline(tol, **TOLERANCE, label=f"tolerance {sci(tol)} m")
    ax.plot([s.t[worst]], [s.error[worst]], "o", color="#000000", ms=6, mfc="white",
            label=f"max {sci(s.error[worst])} m\nat t = {s.t[worst]:.3f} s")  # fmt: skip
    # Four decades below the largest error: the start from exactly zero is off-scale.
    top = 3.0 * max(float(s.error[worst]), tol)
    ax.set_ylim(1e-4 * float(s.error[worst]), top)
    crossed = mark_crossing(ax, s.t, s.error, tol)
    mark_switches(ax, switch_times(results))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("end-effector error [m]")
    ax.legend(**_LEGEND_RIGHT)
    t = results.tracking
    caption = (
        f"Distance of the simulated end effector from the commanded point, on a log "
        f"scale: max {sci(t.max_error_m)} m, rms {sci(t.rms_error_m)} m, final "
        f"{sci(t.final_error_m)} m; split into its components along the path (timing) "
        "and across it (shape). The norm must stay under the check's tolerance (red "
        "dashed)."
        + crossed
        + _if_switch(
            results,
            " The dotted line marks the switch of the acceleration; an "
            "error that jumps there points to the controls.",
        )
    )
    return drawn(fig_id, fig, title="Tracking error", caption=caption)


def joints_figure(results: Results) -> SvgFigure:
    fig_id = "fig-joints"
    s = results.series.decimated()  # the rows of the JSON
    rows = (
        (s.theta, "θ", "angle [deg]"),
        (s.omega, "ω", "rate [deg/s]"),
        (s.alpha, "α", "acceleration [deg/s²]"),
    )
    fig = Plot(10.0, 6.0, right=0.8, top=0.15, hspace=0.18)
    axes = fig.subplots(3, 1, sharex=True)
    for ax, (values, symbol, label) in zip(axes, rows, strict=True):
        for j in range(2):
            line(ax, s.t, values[:, j] * _DEG, color=JOINTS[j], label=f"{symbol}{j + 1}")
        mark_switches(ax, switch_times(results))
        ax.set_ylabel(label)
        ax.legend(**_LEGEND_RIGHT)
    axes[-1].set_xlabel("t [s]")
    caption = (
        "The commanded joint motion, by inverse kinematics, (2.13) and (2.14), in "
        "degrees. Angles and rates must be continuous"
        + _if_switch(
            results,
            "; the accelerations jump at the switch (dotted line), "
            "where the end effector's acceleration jumps",
        )
        + ". A move from rest to rest starts and ends with both rates at zero."
    )
    return drawn(fig_id, fig, title="Joint motion", caption=caption)


def torques_figure(results: Results) -> SvgFigure:
    fig_id = "fig-torques"
    s = results.series.decimated()  # the rows of the JSON
    # The analytic-vs-engine differences often coincide; the wider one goes underneath.
    pairs = (
        (s.tau_analytic - s.tau_rnea, "|analytic − RNEA|", {"color": RNEA["color"], "lw": 3.0}),
        (s.tau_analytic - s.tau_mujoco, "|analytic − mj_inverse|",
         {"color": MUJOCO["color"], "lw": 1.2}),
        (s.tau_rnea - s.tau_mujoco, "|RNEA − mj_inverse|", {"color": "#777777", "lw": 0.9}),
    )  # fmt: skip
    check = find(results.checks, CheckId.TORQUE_RNEA)
    fig = Plot(10.0, 6.0, right=2.5, top=0.3, hspace=0.3)
    axes = fig.subplots(2, 2, sharex=True)
    for j in range(2):
        top, bottom = axes[j], axes[2 + j]
        for tau, look in (
            (s.tau_analytic, ANALYTIC),
            (s.tau_rnea, RNEA),
            (s.tau_mujoco, MUJOCO),
        ):
            line(top, s.t, tau[:, j], **look)
        top.set_title(f"τ{j + 1}")
        top.set_ylabel(f"τ{j + 1} [N·m]")
        bottom.set_yscale("log")
        for diff, label, look in pairs:
            line(bottom, s.t, np.abs(diff[:, j]), label=label, **look)
        bottom.axhline(check.tolerance, **TOLERANCE,
                       label=f"tolerance {sci(check.tolerance)} N·m")  # fmt: skip
        bottom.set_title(f"τ{j + 1}: differences between pairs")
        bottom.set_ylabel("difference [N·m]")
        bottom.set_xlabel("t [s]")
        for ax in (top, bottom):
            mark_switches(ax, switch_times(results))
    axes[1].legend(**_LEGEND_RIGHT)
    axes[3].legend(**_LEGEND_RIGHT)
    caption = (
        "Top: the joint torques by the book's closed form, Pinocchio's recursive "
        "Newton–Euler and MuJoCo's inverse dynamics, drawn over each other: they must "
        "coincide, so that one curve shows. Bottom, on a log scale: the differences "
        "between each pair, under the check's tolerance (red dashed). Round-off sits "
        "orders of magnitude below it; gaps are states where two computations agree "
        "exactly. A wrong mass, length or gravity, or damping in the model, lifts a "
        "difference toward the scale of the torques themselves."
    )
    return drawn(fig_id, fig, title="Joint torques three ways", caption=caption)


def parts_figure(results: Results) -> SvgFigure:
    fig_id = "fig-parts"
    s = results.series.decimated()  # the rows of the JSON
    rms = {name: np.sqrt(np.mean(values**2, axis=0)) for name, values in s.parts.items()}
    largest = [max(rms, key=lambda name: float(rms[name][j])) for j in range(2)]
    fig = Plot(10.0, 3.6, right=1.9, top=0.3)
    axes = fig.subplots(1, 2, sharex=True)
    for j, ax in enumerate(axes):
        for name, values in s.parts.items():
            line(ax, s.t, values[:, j], color=PARTS.get(name, "#999999"), lw=1.4, label=name)
        line(ax, s.t, s.tau_analytic[:, j], **{**ANALYTIC, "label": "total (analytic)"})
        mark_switches(ax, switch_times(results))
        ax.set_title(f"τ{j + 1} by part")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"τ{j + 1} [N·m]")
    axes[1].legend(**_LEGEND_RIGHT)
    caption = (
        "The analytic torque of each joint split as the book names its terms: "
        "accelerating (terms in α), centrifugal (in a squared rate), Coriolis (in "
        "ω1 ω2; τ2 has none) and gravitational (in g); the parts add up to the total "
        f"(blue). The largest part, by rms, is {_for_each_joint(largest)}."
        + _if_switch(
            results, " Look at which part jumps at the switch: only the accelerating one can."
        )
    )
    return drawn(fig_id, fig, title="Torques by the book's parts", caption=caption)


def _if_switch(results: Results, text: str) -> str:
    """`text` for a motion profile with a switch (a jump of the acceleration), else ""."""
    return text if switch_times(results) else ""


def _for_each_joint(names: list[str]) -> str:
    if names[0] == names[1]:
        return f"{names[0]} for both joints"
    return f"{names[0]} for τ1 and {names[1]} for τ2"


FIGURES: tuple[Callable[[Results], SvgFigure], ...] = (
    path_figure,
    animation.motion_figure,
    tracking_figure,
    joints_figure,
    torques_figure,
    parts_figure,
    study_figures.convergence_figure,
    study_figures.energy_figure,
)


def figures(results: Results) -> list[SvgFigure]:
    """Every figure of the page, in order."""
    return [make(results) for make in FIGURES]
