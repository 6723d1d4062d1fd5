"""The side by side's figures: the engines' state difference, each one's distance from the
path, and the error-vs-dt sweep with Warp's float32 floor.

Like :mod:`validate.render.run_figures`, each draws from the result alone and returns an
SvgFigure with a stable id; :func:`validate.render.html.engines_page` places them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from validate.arrays import FloatArray
from validate.render.figures import (
    JOINTS,
    SvgFigure,
    line,
    log_axis,
    new_figure,
    sci,
    style,
    svg_figure,
)

if TYPE_CHECKING:  # the type only: drawing imports no engine
    from validate.sidebyside import SideBySide

# The three runs look the same in every figure of the page.
C_STYLE: dict[str, Any] = {"color": "#0072B2", "lw": 1.6, "label": "MuJoCo C (float64)"}
WARP_STYLE: dict[str, Any] = {"color": "#D55E00", "lw": 1.6, "label": "MuJoCo Warp (float32)"}
C32_STYLE: dict[str, Any] = {
    "color": "#009E73", "lw": 1.2, "ls": (0, (4, 2)), "label": "MuJoCo C, float32 controls",
}  # fmt: skip


def figures(r: SideBySide) -> tuple[SvgFigure, ...]:
    """The page's figures, in page order."""
    return (difference_figure(r), path_error_figure(r), sweep_figure(r))


def _over_time(
    fig_id: str,
    lines: list[tuple[FloatArray, dict[str, Any]]],
    t: FloatArray,
    *,
    ylabel: str,
    title: str,
    caption: str,
) -> SvgFigure:
    """Time series (each values and line style) on one log axis against t [s]."""
    with style(fig_id):
        fig = new_figure(10.0, 3.6, left=0.9)
        ax = fig.add_subplot()
        for y, kwargs in lines:
            line(ax, t, y, **kwargs)
        log_axis(ax)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.legend(loc="lower right")
        return svg_figure(fig_id, fig, title=title, caption=caption)


def difference_figure(r: SideBySide) -> SvgFigure:
    """|theta_warp - theta_C| per joint and |EE_warp - EE_C| over time, log scale."""
    s = r.series.decimated()
    joints = [
        (s.theta_diff[:, j], {"color": JOINTS[j], "label": f"|Δθ{j + 1}| [rad]"}) for j in range(2)
    ]
    return _over_time(
        "fig-engines-difference",
        [*joints, (s.ee_diff, {"color": "#555555", "lw": 1.8, "label": "|ΔEE| [m]"})],
        s.t,
        ylabel="Warp − C",
        title="Warp against C at the same dt and controls",
        caption=f"The two engines' joint angles and end effectors apart, at dt = {r.dt:g} s. "
        "Both step the same discrete map, so the integrator's error cancels: what is left is "
        "float32's rounding, step after step, grown under gravity. The largest "
        f"end-effector gap is {sci(float(r.series.ee_diff.max()))} m; the checks hold it to "
        "the a-priori float32 bound.",
    )


def path_error_figure(r: SideBySide) -> SvgFigure:
    """Each engine's distance from the book's path over time, log scale."""
    s = r.series.decimated()
    return _over_time(
        "fig-engines-path",
        [(s.path_error_c, C_STYLE), (s.path_error_warp, WARP_STYLE)],
        s.t,
        ylabel="|EE − path| [m]",
        title="Each engine's distance from the book's path",
        caption=f"The end effector's distance from the commanded point of the straight path "
        f"at dt = {r.dt:g} s: MuJoCo C's is the integrator's truncation (max "
        f"{sci(float(r.series.path_error_c.max()))} m); where Warp's lies above it, float32 "
        f"sets it (max {sci(float(r.series.path_error_warp.max()))} m).",
    )


def sweep_figure(r: SideBySide) -> SvgFigure:
    """Max end-effector error vs dt, log-log, for C, Warp and C with float32 controls."""
    sw = r.sweep
    dts = np.asarray(sw.dts) * 1e3
    with style("fig-engines-sweep"):
        fig = new_figure(10.0, 4.2, left=0.9)
        ax = fig.add_subplot()
        ax.plot(dts, sw.c, marker="o", **C_STYLE)
        ax.plot(dts, sw.warp, marker="s", **WARP_STYLE)
        ax.plot(dts, sw.c_float32_controls, marker="^", ms=4, **C32_STYLE)
        if sw.floor_m is not None and sw.floor_dt is not None:
            ax.axhline(sw.floor_m, color="#B00020", lw=1.0, ls=":", label="Warp's float32 floor")
            ax.axvline(sw.floor_dt * 1e3, color="#B00020", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_xticks(dts, [f"{h:g}" for h in dts], minor=False)
        ax.minorticks_off()
        log_axis(ax)
        ax.set_xlabel("dt [ms]")
        ax.set_ylabel("max |EE − path| [m]")
        ax.legend(loc="upper left")
        # What sets the floor is said only where there is one (else "no floor" twice).
        if sw.floor_m is not None and sw.floor_dt is not None:
            above = " above its floor"
            floor = (
                f"Warp's error stops shrinking below dt = {sw.floor_dt * 1e3:g} ms, at about "
                f"{sci(sw.floor_m, 2)} m (dotted). What sets it: {sw.attribution}"
            )
        else:
            above, floor = "", "Warp's error shrinks over the whole sweep: no float32 floor in it"
        return svg_figure(
            "fig-engines-sweep",
            fig,
            title="Error against dt: where float32 stops Warp",
            caption=f"The largest end-effector error of each run. The integrator ({r.integrator}) "
            f"with held controls is of order {sw.expected_order}: its error falls as "
            f"{_power_of_dt(sw.expected_order)} (C's observed order {sw.observed_order_c:.2f}, "
            f"Warp's {sw.observed_order_warp:.2f}{above}). "
            f"{floor}.",
        )


def _power_of_dt(order: int) -> str:
    """dt to the power `order`, as the captions write it: dt, dt², dt⁴."""
    return "dt" + (
        "" if order == 1 else str(order).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
    )
