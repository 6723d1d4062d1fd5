"""The side by side's figures: the engines' state difference, each one's distance from the
path, and the error-vs-dt sweep with Warp's float32 floor.

Like :mod:`validate.render.run_figures`, each draws from the result alone, straight to
SVG (:mod:`validate.render.svgplot`), and returns an SvgFigure with a stable id;
:func:`validate.render.html.engines_page` places them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from validate.arrays import FloatArray
from validate.checks.check import CheckId
from validate.render.figures import JOINTS, TOLERANCE, SvgFigure, drawn, line, sci
from validate.render.svgplot import Axes, Plot

if TYPE_CHECKING:  # the type only: drawing imports no engine
    from validate.checks.check import Check
    from validate.sidebyside import SideBySide

# The three runs look the same in every figure of the page; line styles as well as
# colours tell them apart.
C_STYLE: dict[str, Any] = {"color": "#0072B2", "lw": 1.6, "label": "MuJoCo C (float64)"}
WARP_STYLE: dict[str, Any] = {
    "color": "#D55E00", "lw": 1.6, "ls": (0, (6, 2)), "label": "MuJoCo Warp (float32)",
}  # fmt: skip
C32_STYLE: dict[str, Any] = {
    "color": "#009E73", "lw": 1.2, "ls": (0, (1, 2)), "label": "MuJoCo C, float32 controls",
}  # fmt: skip
_REFERENCE: dict[str, Any] = {"color": "#777777", "lw": 1.0, "ls": (0, (5, 3)), "zorder": 1}
_FLOOR: dict[str, Any] = {"color": "#B00020", "lw": 1.0, "ls": ":"}
_LEGEND_RIGHT: dict[str, Any] = {"loc": "center left", "bbox_to_anchor": (1.02, 0.5)}
_OFFSET = 0.3  # the reference slope, a factor under C's coarsest error


def figures(r: SideBySide) -> tuple[SvgFigure, ...]:
    """The page's figures, in page order."""
    return (difference_figure(r), path_error_figure(r), sweep_figure(r))


def _tolerance(r: SideBySide, name: CheckId) -> Check | None:
    return next((c for c in r.checks if c.name == name), None)


def _bound(ax: Axes, check: Check | None, unit: str) -> str:
    """The check's tolerance as a red dashed line; what the caption says of it."""
    if check is None:
        return ""
    ax.axhline(check.tolerance, **TOLERANCE, label=f"tolerance {sci(check.tolerance)} {unit}")
    return f"its tolerance {sci(check.tolerance)} {unit} (red dashed)"


def _over_time(ax: Axes, t: FloatArray, lines: list[tuple[FloatArray, dict[str, Any]]]) -> None:
    """Time series (each values and line style) on a log axis against t [s]."""
    for y, kwargs in lines:
        line(ax, t, y, **kwargs)
    ax.set_yscale("log")
    ax.legend(**_LEGEND_RIGHT)


def difference_figure(r: SideBySide) -> SvgFigure:
    """|theta_warp - theta_C| per joint [rad] above, |EE_warp - EE_C| [m] below, each on
    its own log axis with its check's tolerance."""
    s = r.series.decimated()
    fig = Plot(10.0, 5.2, right=2.6, top=0.3, hspace=0.5)
    top, bottom = fig.subplots(2, 1, sharex=True)
    joints = [
        (s.theta_diff[:, j], {"color": JOINTS[j], "lw": 1.4, "ls": ls, "label": f"|Δθ{j + 1}|"})
        for j, ls in enumerate(["-", (0, (5, 2))])
    ]
    _over_time(top, s.t, joints)
    theta = _bound(top, _tolerance(r, CheckId.ENGINES_THETA), "rad")
    top.set_ylabel("joint angle [rad]")
    top.set_title("Joint angles: |Warp − C| per joint")
    _over_time(bottom, s.t, [(s.ee_diff, {"color": "#555555", "lw": 1.6, "label": "|ΔEE|"})])
    ee = _bound(bottom, _tolerance(r, CheckId.ENGINES_EE), "m")
    bottom.set_ylabel("end effector [m]")
    bottom.set_title("End effector: |Warp − C|")
    bottom.set_xlabel("t [s]")
    theta_max = float(r.series.theta_diff.max())
    ee_max = float(r.series.ee_diff.max())
    caption = (
        f"The two engines' joint angles (top, rad) and end effectors (bottom, m) apart, at "
        f"dt = {r.dt:g} s, on log scales. Both step the same discrete map, so the "
        "integrator's error cancels: what is left is float32's rounding, step after step, "
        f"grown under gravity. The largest gaps are {sci(theta_max)} rad"
        + (f" against {theta}" if theta else "")
        + f" and {sci(ee_max)} m"
        + (f" against {ee}" if ee else "")
        + ": the a-priori float32 bounds."
    )
    return drawn("fig-engines-difference", fig, title="Warp against C at the same dt and controls",
                 caption=caption)  # fmt: skip


def path_error_figure(r: SideBySide) -> SvgFigure:
    """Each engine's distance from the book's path over time, log scale."""
    s = r.series.decimated()
    fig = Plot(10.0, 3.6, right=2.6, top=0.15)
    (ax,) = fig.subplots()
    _over_time(ax, s.t, [(s.path_error_c, C_STYLE), (s.path_error_warp, WARP_STYLE)])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|EE − path| [m]")
    return drawn(
        "fig-engines-path",
        fig,
        title="Each engine's distance from the book's path",
        caption=f"The end effector's distance from the commanded point of the straight path "
        f"at dt = {r.dt:g} s: MuJoCo C's is the integrator's truncation (max "
        f"{sci(float(r.series.path_error_c.max()))} m); where Warp's lies above it, float32 "
        f"sets it (max {sci(float(r.series.path_error_warp.max()))} m).",
    )


def sweep_figure(r: SideBySide) -> SvgFigure:
    """Max end-effector error vs dt, log-log, for C, Warp and C with float32 controls,
    with the integrator's reference slope and Warp's floor."""
    sw = r.sweep
    dts = np.asarray(sw.dts) * 1e3
    fig = Plot(10.0, 4.2, right=2.9, top=0.15)
    (ax,) = fig.subplots()
    # Each run its line style and marker (drawn large to small, so none hides another).
    ax.plot(dts, sw.c, "o-", ms=8, zorder=2, **C_STYLE)
    ax.plot(dts, sw.warp, "s-", ms=5, zorder=3, **WARP_STYLE)
    ax.plot(dts, sw.c_float32_controls, "^-", ms=4, mfc="white", zorder=4, **C32_STYLE)
    # The integrator's slope, a factor under C's error at the coarsest step, so that it
    # does not hide the points it is compared with.
    order = sw.expected_order
    reference = _OFFSET * sw.c[0] * (dts / dts[0]) ** order
    ax.plot(dts, reference, **_REFERENCE, label=f"slope {order} (dt{_power(order)})")
    if sw.floor_m is not None and sw.floor_dt is not None:
        ax.axhline(sw.floor_m, **_FLOOR, label=f"Warp's float32 floor {sci(sw.floor_m, 2)} m")
        ax.axvline(sw.floor_dt * 1e3, **{**_FLOOR, "lw": 0.8})
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(dts, [f"{h:g}" for h in dts])
    ax.set_xlabel("dt [ms]")
    ax.set_ylabel("max |EE − path| [m]")
    ax.legend(**_LEGEND_RIGHT)
    # What sets the floor is said only where there is one (else "no floor" twice).
    if sw.floor_m is not None and sw.floor_dt is not None:
        above = " above its floor"
        floor = (
            f"Warp's error stops shrinking below dt = {sw.floor_dt * 1e3:g} ms, at about "
            f"{sci(sw.floor_m, 2)} m (dotted). What sets it: {sw.attribution}"
        )
    else:
        above, floor = "", "Warp's error shrinks over the whole sweep: no float32 floor in it"
    return drawn(
        "fig-engines-sweep",
        fig,
        title="Error against dt: where float32 stops Warp",
        caption=f"The largest end-effector error of each run. The integrator ({r.integrator}) "
        f"with held controls is of order {sw.expected_order}: its error falls as "
        f"{_power_of_dt(sw.expected_order)} (C's observed order {sw.observed_order_c:.2f}, "
        f"Warp's {sw.observed_order_warp:.2f}{above}); dashed grey, the slope "
        f"{sw.expected_order} it falls along. "
        f"{floor}.",
    )


def _power(order: int) -> str:
    return "" if order == 1 else str(order).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))


def _power_of_dt(order: int) -> str:
    """dt to the power `order`, as the captions write it: dt, dt², dt⁴."""
    return "dt" + _power(order)
