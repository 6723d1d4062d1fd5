"""The cross-check's figure: the largest gap as loaded and after each attribution step.

Like :mod:`validate.render.run_figures`, it draws from the result alone and returns an
SvgFigure with a stable id; :func:`validate.render.html.crosscheck_page` places it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from validate.render.figures import SvgFigure, new_figure, style, svg_figure

if TYPE_CHECKING:  # the type only: drawing imports no engine
    from validate.crosscheck import Crosscheck


def gap_figure(r: Crosscheck) -> SvgFigure:
    """The largest gap as loaded and after each attribution step, on a log axis."""
    labels = ["as loaded", *(s.done for s in r.steps)]
    values = [r.plain.max, *(s.after.max for s in r.steps)]
    floor = min(v for v in [*values, r.bound] if v > 0) / 10 if any(values) else 1e-17
    with style("fig-gap"):
        # The run page's figure width, so both pages set figures at one scale.
        fig = new_figure(10.0, 3.6, left=0.9, bottom=0.8, top=0.3)
        ax = fig.add_subplot()
        ax.bar(range(len(values)), [max(v, floor) for v in values], color="#3a6ea5")
        ax.axhline(r.bound, color="#a11", linestyle="--", label=f"bound {r.bound:.3g} N·m")
        ax.set_yscale("log")
        ax.set_xticks(range(len(values)), labels, rotation=20)
        ax.set_ylabel("max |τ_MuJoCo − τ_RNEA| [N·m]")
        ax.legend(loc="upper right")
        return svg_figure(
            "fig-gap",
            fig,
            title="The gap as each effect is removed in turn",
            caption="Each bar is the largest gap over the states with that effect and all "
            "to its left removed. An effect is part of the gap when removing it moves the "
            "gap by more than the bound on some state, alone or in turn, whether or not "
            "the largest gap falls. The last bar must fall below the dashed bound.",
        )
