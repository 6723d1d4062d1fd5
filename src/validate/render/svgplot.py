"""Line plots written straight to SVG, for the run page's figures: no matplotlib.

The run page is drawn on every run; matplotlib spent about 40 ms on each of its 15 panels
(ticks, text layout, artists), more than the rest of the page together. This module
writes the few things those figures use (lines, markers, reference lines, log and linear
axes with grid, titles, labels, legends, annotations) as SVG elements, text as text, in
units of points (a 10 in figure is 720 units wide, as matplotlib's was, so the page's
stylesheet sizes it alike). The API is the subset of matplotlib's Axes that the figures
call, with its names and defaults (5 % margins, ticks at round numbers, decades on a log
axis); :mod:`validate.render.svgdraw` writes the elements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from validate.arrays import FloatArray
from validate.render import svgdraw


@dataclass(eq=False)
class Axes:
    """One panel at (x, y, w, h) [pt] from the figure's top left corner."""

    box: tuple[float, float, float, float]
    items: list[tuple[float, str, dict[str, Any]]] = field(default_factory=list)
    log: dict[str, bool] = field(default_factory=lambda: {"x": False, "y": False})
    lim: dict[str, tuple[float, float] | None] = field(
        default_factory=lambda: {"x": None, "y": None}
    )
    ticks: dict[str, tuple[list[float], list[str]] | None] = field(
        default_factory=lambda: {"x": None, "y": None}
    )
    margin: float = 0.05
    title: str = ""
    xlabel: str = ""
    ylabel: str = ""
    legend_at: str | None = None
    equal: bool = False
    off: bool = False
    xticklabels: bool = True
    xrotation: float = 0.0  # the x tick labels' turn [deg]
    notes: list[tuple[str, tuple[float, float], dict[str, Any]]] = field(default_factory=list)
    share: list[Axes] = field(default_factory=list, repr=False)  # panels sharing its x range

    def plot(
        self,
        x: Any,
        y: Any,
        fmt: str | None = None,
        *,
        color: str,
        lw: float = 1.5,
        ls: Any = "-",
        alpha: float = 1.0,
        ms: float = 6.0,
        mfc: str | None = None,
        mec: str | None = None,
        mew: float = 1.0,
        label: str | None = None,
        zorder: float = 2.0,
        solid_capstyle: str = "butt",
    ) -> None:
        """As matplotlib's: a line through (x, y), or markers with `fmt` one of _MARKERS,
        or both with `fmt` a marker and '-' ("o-"); NaN or, on a log axis, a value <= 0
        breaks the line."""
        color = svgdraw.grey(color)
        joined = fmt is not None and len(fmt) > 1 and fmt.endswith("-")
        style = {
            "color": color,
            "lw": lw,
            "ls": ls,
            "alpha": alpha,
            "marker": fmt[:-1] if joined and fmt else fmt,
            "ms": ms,
            "mfc": mfc or color,
            "mec": mec or color,
            "mew": mew,
            "label": label,
            "line": fmt is None or joined,
            "cap": solid_capstyle,
        }
        xy = np.column_stack([np.asarray(x, float).ravel(), np.asarray(y, float).ravel()])
        self.items.append((zorder, "line", {**style, "xy": xy}))

    def bar(
        self,
        x: Any,
        height: Any,
        *,
        color: str,
        width: float = 0.8,
        label: str | None = None,
        zorder: float = 1.0,
    ) -> None:
        """As matplotlib's: bars `width` wide centred at x, from the axis' bottom on a log
        axis (from 0 on a linear one) up to `height`; a height <= 0 on a log axis is none."""
        centres = np.asarray(x, float).ravel()
        tops = np.asarray(height, float).ravel()
        # The bars' edges and tops, so the axis' range holds them whole.
        edges = np.concatenate([centres - width / 2, centres + width / 2])
        style = {"color": svgdraw.grey(color), "label": label, "line": False, "marker": None}
        xy = np.column_stack([edges, np.concatenate([tops, tops])])
        self.items.append((zorder, "bar", {**style, "xy": xy, "bars": (centres, tops, width)}))

    def axhline(self, y: float, **style: Any) -> None:
        self.plot([np.nan, np.nan], [y, y], **style)
        self.items[-1][2]["span"] = "x"

    def axvline(self, x: float, **style: Any) -> None:
        self.plot([x, x], [np.nan, np.nan], **style)
        self.items[-1][2]["span"] = "y"

    def annotate(
        self,
        s: str,
        xy: tuple[float, float],
        *,
        xytext: tuple[float, float] = (0, 0),
        textcoords: str = "offset points",
        fontsize: float = 9.0,
        color: str = "#000000",
        ha: str = "left",
        va: str = "baseline",
    ) -> None:
        """Text at the data point `xy` moved by `xytext` [pt] (up is positive)."""
        assert textcoords == "offset points"
        self.notes.append(
            (s, xy, {"offset": xytext, "size": fontsize, "color": color, "ha": ha, "va": va})
        )

    def set_title(self, s: str) -> None:
        self.title = s

    def set_xlabel(self, s: str) -> None:
        self.xlabel = s

    def set_ylabel(self, s: str) -> None:
        self.ylabel = s

    def set_xlim(self, lo: float, hi: float) -> None:
        self.lim["x"] = (lo, hi)

    def set_ylim(self, lo: float, hi: float) -> None:
        self.lim["y"] = (lo, hi)

    def set_xscale(self, scale: str) -> None:
        self.log["x"] = scale == "log"

    def set_yscale(self, scale: str) -> None:
        self.log["y"] = scale == "log"

    def set_xticks(self, values: Any, labels: list[str], *, rotation: float = 0.0) -> None:
        """Ticks at `values`; with `rotation` [deg] each label turned counter-clockwise
        by it, ending at its tick (matplotlib's ha='right')."""
        self.ticks["x"] = ([float(v) for v in values], list(labels))
        self.xrotation = rotation

    def margins(self, m: float) -> None:
        self.margin = m

    def set_aspect(self, aspect: str, adjustable: str = "datalim") -> None:
        self.equal = aspect == "equal" and adjustable == "datalim"

    def set_axis_off(self) -> None:
        self.off = True

    def legend(
        self, *, loc: str = "best", bbox_to_anchor: Any = None, fontsize: float = 9.0
    ) -> None:
        """'center left' beside the panel (its right); 'lower right' at bbox_to_anchor
        (1, 1): above the panel, at its right; or 'best': the emptiest corner."""
        del fontsize
        above = loc == "lower right" and tuple(bbox_to_anchor or ()) == (1.0, 1.0)
        self.legend_at = "right" if loc == "center left" else "above" if above else "best"

    # The data's range on one axis, spans and breaks excluded.
    def _data(self, k: int) -> FloatArray:
        name = "xy"[k]
        values = [d["xy"][:, k] for _, _, d in self.items if d.get("span") != name]
        v = np.concatenate(values) if values else np.array([0.0, 1.0])
        v = v[np.isfinite(v)]
        return v[v > 0] if self.log[name] else v

    def limits(self, name: str, data: FloatArray | None = None) -> tuple[float, float]:
        fixed = self.lim[name]
        if fixed is not None:
            return fixed
        v = self._data("xy".index(name)) if data is None else data
        if not len(v):
            return (0.1, 1.0) if self.log[name] else (0.0, 1.0)
        lo, hi = float(v.min()), float(v.max())
        if self.log[name]:
            lo, hi = math.log10(lo), math.log10(hi)
        if hi == lo:
            lo, hi = lo - 0.5, hi + 0.5
        pad = self.margin * (hi - lo)
        lo, hi = lo - pad, hi + pad
        return (10**lo, 10**hi) if self.log[name] else (lo, hi)


# matplotlib's figure.subplot.* as the figures set them.
MARGINS = {"left": 0.8, "right": 0.2, "bottom": 0.65, "top": 0.35, "wspace": 0.25, "hspace": 0.45}


class Plot:
    """A figure of panels, in the layout of matplotlib's `subplots_adjust` (margins [in])."""

    def __init__(self, width_in: float, height_in: float, **margins: float) -> None:
        """`margins` [in]: left, right, bottom, top; wspace, hspace as fractions of a panel."""
        m = {**MARGINS, **margins}
        self.w, self.h = 72.0 * width_in, 72.0 * height_in
        self.frame = (
            72.0 * m["left"],
            72.0 * m["top"],
            self.w - 72.0 * (m["left"] + m["right"]),
            self.h - 72.0 * (m["top"] + m["bottom"]),
        )
        self.space = (m["wspace"], m["hspace"])
        self.panels: list[Axes] = []

    def subplots(
        self,
        rows: int = 1,
        cols: int = 1,
        *,
        width_ratios: tuple[float, ...] | None = None,
        sharex: bool = False,
    ) -> list[Axes]:
        """Panels row by row; with `sharex` one x range, tick labels on the bottom row only."""
        x0, y0, fw, fh = self.frame
        ratios = np.asarray(width_ratios or (1.0,) * cols, dtype=float)
        cell_w = fw / (cols + self.space[0] * (cols - 1))
        widths = cell_w * cols * ratios / ratios.sum()
        cell_h = fh / (rows + self.space[1] * (rows - 1))
        panels = []
        for r in range(rows):
            for c in range(cols):
                x = x0 + float(widths[:c].sum()) + c * self.space[0] * cell_w
                y = y0 + r * (1 + self.space[1]) * cell_h
                panels.append(
                    Axes((x, y, float(widths[c]), cell_h), xticklabels=not sharex or r == rows - 1)
                )
        if sharex:
            for column in range(cols):
                for a in panels[column::cols]:
                    a.share = panels[column::cols]
        self.panels += panels
        return panels

    def svg(self, fig_id: str, label: str) -> str:
        """The figure as inline SVG, its ids prefixed by `fig_id`."""
        body = [svgdraw.panel(a, f"{fig_id}-clip{k}") for k, a in enumerate(self.panels)]
        w, h = svgdraw.num(self.w), svgdraw.num(self.h)
        return (
            f'<svg xmlns="http://www.w3.org/2000/svg" role="img" '
            f'aria-label="{svgdraw.esc(label)}" width="{w}pt" height="{h}pt" '
            f'viewBox="0 0 {w} {h}" font-family="{svgdraw.esc(svgdraw.FONT)}" '
            'stroke-linejoin="round">\n' + "\n".join(body) + "\n</svg>\n"
        )
