"""The cross-check's figure: the largest gap as loaded and after each attribution step.

Like :mod:`validate.render.run_figures`, it draws from the result alone, straight to SVG
(:mod:`validate.render.svgplot`: matplotlib's import and text layout cost about 1.5 s of a
page drawn in a fresh process), and returns an SvgFigure with a stable id;
:func:`validate.render.crosscheck_page.page` places it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from validate.render.figures import SvgFigure, drawn, sci
from validate.render.svgplot import Plot

if TYPE_CHECKING:  # the type only: drawing imports no engine
    from validate.crosscheck import Crosscheck


def caption(r: Crosscheck) -> str:
    """What the figure shows of this cross-check: the gap as loaded against the bound,
    what removing the effects it is made of leaves, and what that means."""
    plain, left, bound = r.plain.max, r.remaining.max, r.bound
    text = (
        f"Each bar is the largest gap over the {r.n_states} states with that effect and all "
        f"to its left removed; the dashed line is the bound, {sci(bound)} N·m. As loaded the "
        f"gap is {sci(plain)} N·m, "
    )
    if plain <= bound:
        text += "within the bound: the libraries agree with the model as it is."
    else:
        made_of = ", ".join(r.explained_by) or "no effect removed"
        text += f"{sci(plain / bound)} times the bound; it is made of: {made_of}."
    if left <= bound:
        text += (
            f" With every effect removed {sci(left)} N·m remains, under the bound: the two "
            "libraries read the same rigid-body dynamics."
        )
    else:
        where = r.differences[0].short() if r.differences else "no body differs"
        text += (
            f" With every effect removed {sci(left)} N·m remains, {sci(left / bound)} times the "
            f"bound: the rigid-body dynamics differ ({where})."
        )
    return text


def gap_figure(r: Crosscheck) -> SvgFigure:
    """The largest gap as loaded and after each attribution step, on a log axis."""
    labels = ["as loaded", *(s.done for s in r.steps)]
    values = [r.plain.max, *(s.after.max for s in r.steps)]
    floor = min(v for v in [*values, r.bound] if v > 0) / 10 if any(values) else 1e-17
    # The run page's figure width, so both pages set figures at one scale; the bottom
    # margin holds the turned step names (the longest, 24 characters, 50 pt deep at 20°).
    fig = Plot(10.0, 4.2, left=0.9, bottom=1.1, top=0.6)
    (ax,) = fig.subplots()
    ax.bar(range(len(values)), [max(v, floor) for v in values], color="#3a6ea5")
    ax.axhline(r.bound, color="#a11", ls="--", label=f"bound {sci(r.bound)} N·m")
    ax.set_yscale("log")
    ax.set_xticks(range(len(values)), labels, rotation=20)
    ax.set_ylabel("max |τ_MuJoCo − τ_RNEA| [N·m]")
    # Above the axes, where no bar can be.
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0))
    return drawn(
        "fig-gap", fig, title="The gap as each effect is removed in turn", caption=caption(r)
    )
