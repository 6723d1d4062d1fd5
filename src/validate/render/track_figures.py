"""`track`'s figures: the frame's error against time with its tolerance, the joint
angles, the torque computations' differences, and the error against dt with the
integrator's reference slope. From the results alone, written straight to SVG
(:mod:`validate.render.svgplot`, as the run page's)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from validate.checks.check import CheckId
from validate.render.figures import (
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
from validate.task.line import line_frame

if TYPE_CHECKING:
    from validate.track_results import TrackResults

# Line styles as well as colours: a curve stays told apart in grey.
_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (3, 1, 1, 1, 1, 1)))
_COLOURS = ("#332288", "#AA4499", "#117733", "#DDCC77", "#88CCEE", "#CC6677")


def figures(r: TrackResults) -> tuple[SvgFigure, ...]:
    """The page's figures, in its order."""
    return (_error(r), _deviation(r), _order(r), _joints(r), _torques(r))


def _error(r: TrackResults) -> SvgFigure:
    s = r.series
    fig_id = "fig-track-error"
    fig = Plot(7.0, 3.0)
    (ax,) = fig.subplots()
    k = plot_indices(s.error)
    factor, unit = _length_unit(max(float(np.nanmax(s.error)), r.tracking_tolerance_m))
    error = factor * s.error[k]
    line(ax, s.t[k], error, color="#0072B2", label="distance from the line's point")
    ax.axhline(factor * r.tracking_tolerance_m, label="tolerance", **TOLERANCE)
    crossed = mark_crossing(ax, s.t[k], error, factor * r.tracking_tolerance_m)
    mark_switches(ax, r.settings.switch_times)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"error [{unit}]")
    ax.legend(loc="best")
    tol = r.tracking_tolerance_m
    verdict = (
        "within" if r.max_error_m <= tol else f"{sci(r.max_error_m / tol)} times"
    ) + f" the {sci(tol)} m tolerance (dashed)"
    caption = (
        f"The simulated frame's distance from the commanded point, {r.settings.integrator} "
        f"at dt = {r.settings.dt:g} s: largest {sci(r.max_error_m)} m, {verdict}. Open "
        "loop, an integrator's error grows over the move; the dotted lines are the "
        "profile's switch times." + crossed
    )
    return drawn(fig_id, fig, title="Tracking error of the frame", caption=caption)


def _deviation(r: TrackResults) -> SvgFigure:
    s = r.series
    fig_id = "fig-track-deviation"
    _, u, w = line_frame(np.array(r.settings.move) / np.linalg.norm(r.settings.move))
    dev = s.deviation
    factor, unit = _length_unit(max(float(np.nanmax(np.abs(dev))), 1e-300))
    fig = Plot(10.0, 3.6, right=0.3, top=0.3, wspace=0.35)
    left, right = fig.subplots(1, 2, width_ratios=(2.0, 1.0))
    k = plot_indices(*dev.T)
    for j, (name, colour, ls) in enumerate(
        (("along the line", "#0072B2", "-"), ("across, u", "#D55E00", "--"),
         ("across, w", "#009E73", "-."))
    ):  # fmt: skip
        line(left, s.t[k], factor * dev[k, j], color=colour, ls=ls, label=name)
    mark_switches(left, r.settings.switch_times)
    left.set_xlabel("t [s]")
    left.set_ylabel(f"deviation [{unit}]")
    left.legend(loc="best")
    right.plot(factor * dev[k, 1], factor * dev[k, 2], color="#555555", lw=1.2)
    right.plot([factor * dev[-1, 1]], [factor * dev[-1, 2]], "o", color="#555555", ms=5)
    right.plot([0.0], [0.0], "x", color="#000000", ms=6)
    right.set_aspect("equal")
    right.set_xlabel(f"u [{unit}]")
    right.set_ylabel(f"w [{unit}]")
    right.set_title("seen down the line")
    end = factor * dev[-1]
    caption = (
        f"The simulated frame's deviation from the commanded point in the line's own axes: "
        f"along it, and across it along u = {_vec(u)} and w = {_vec(w)} (left, against "
        f"time); on the right the same two across components seen down the line, from the "
        f"cross (the line) to the dot (the end, {end[1]:.3g}, {end[2]:.3g} {unit}). At the "
        f"end it is {end[0]:.3g} {unit} along the line."
    )
    return drawn(fig_id, fig, title="Deviation from the line", caption=caption)


def _vec(x: np.ndarray) -> str:
    return "(" + ", ".join(f"{v:.3g}".replace("-", "−") for v in x + 0.0) + ")"


def _length_unit(largest: float) -> tuple[float, str]:
    """The factor and unit an axis of lengths up to `largest` [m] reads best in."""
    if largest < 1e-3:
        return 1e6, "µm"
    return (1e3, "mm") if largest < 1.0 else (1.0, "m")


def _order(r: TrackResults) -> SvgFigure:
    ref = r.refinement
    fig_id = "fig-track-order"
    fig = Plot(7.0, 3.0)  # the page's width, as the others: its text at their size
    (ax,) = fig.subplots()
    ax.set_xscale("log")
    ax.set_yscale("log")
    dts, errs = np.array(ref.dts), np.array(ref.errors)
    ax.plot(dts, errs, color="#0072B2", label="largest error")
    ax.plot(dts, errs, "o", color="#0072B2")
    slope = errs[0] * (dts / dts[0]) ** ref.expected_order
    ax.plot(dts, slope, ls="--", color="#777777", label=f"slope {ref.expected_order}")
    ax.axhline(r.tracking_tolerance_m, label="tolerance", **TOLERANCE)
    ax.set_xticks(dts, [f"{dt:g}" for dt in dts])  # the three runs' steps, within a decade
    ax.set_xlabel("dt [s]")
    ax.set_ylabel("error [m]")
    ax.legend(loc="best")
    shown = ", ".join(f"{sci(e)} m at {dt:g} s" for e, dt in zip(errs, dts, strict=True))
    order = (
        f"too close to round-off for an order ({sci(ref.floor)} {ref.unit})"
        if not np.isfinite(ref.observed_order)
        else f"falling at order {ref.observed_order:.3g}, where {r.settings.integrator} "
        f"gives {ref.expected_order}"
    )
    caption = (
        f"The largest error: {shown}, {order}. An integrator's error falls along the "
        "reference slope; an error of the model's physics stays level."
    )
    return drawn(fig_id, fig, title="Error against dt", caption=caption)


def _joints(r: TrackResults) -> SvgFigure:
    s = r.series
    fig_id = "fig-track-joints"
    fig = Plot(7.0, 3.2, right=2.2)
    (ax,) = fig.subplots()
    k = plot_indices(*s.theta.T)
    for j, name in enumerate(r.settings.names):
        line(ax, s.t[k], s.theta[k, j], color=_COLOURS[j % 6], ls=_STYLES[j % 6], label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint [rad or m]")
    ax.legend(loc="center left")
    caption = (
        "The joint trajectory of exact inverse kinematics along the line "
        f"({r.settings.equations} by {len(r.settings.active)} joints"
        + (f"; {', '.join(r.settings.locked)} locked" if r.settings.locked else "")
        + ")."
    )
    return drawn(fig_id, fig, title="Joint angles", caption=caption)


def _torques(r: TrackResults) -> SvgFigure:
    s = r.series
    fig_id = "fig-track-torques"
    fig = Plot(7.0, 3.0)
    (ax,) = fig.subplots()
    floor = 1e-300  # a zero difference drawn at the axis' bottom, not dropped
    k = plot_indices(s.tau_crba_gap, s.tau_mj_gap)
    for gap, colour, ls, label in (
        (s.tau_crba_gap, "#D55E00", "--", "|CRBA q'' + NLE - RNEA|"),
        (s.tau_mj_gap, "#009E73", "-", "|mj_inverse - RNEA|"),
    ):
        line(ax, s.t[k], np.maximum(gap[k], floor), color=colour, ls=ls, label=label)
    ax.set_yscale("log")
    bottom = max(1e-17, 0.1 * float(np.min(s.tau_crba_gap[s.tau_crba_gap > 0], initial=1e-16)))
    top = 10.0 * max(float(np.max(s.tau_crba_gap)), float(np.max(s.tau_mj_gap)), bottom)
    ax.set_ylim(bottom, top)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("largest difference [N·m]")
    ax.legend(loc="best")
    found = {c.name: c for c in r.checks}
    parts = []
    for name, gap in ((CheckId.TRACK_TORQUE_CRBA, s.tau_crba_gap),
                      (CheckId.TRACK_TORQUE_MJ_INVERSE, s.tau_mj_gap)):  # fmt: skip
        c = found.get(name)
        bound = f" (tolerance {sci(c.tolerance)} N·m)" if c is not None else ""
        parts.append(f"{name.split(' vs ')[1]} at most {sci(float(np.max(gap)))} N·m{bound}")
    caption = (
        "How far the other two torque computations are from RNEA's at each state (the "
        f"largest over the joints): {'; '.join(parts)}. Round-off when the models agree."
    )
    return drawn(fig_id, fig, title="Torques three ways", caption=caption)
