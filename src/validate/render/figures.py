"""Figures as inline SVG: the figure helpers, the shared styles, downsampling.

Every page's figures are drawn by :mod:`validate.render.svgplot`, straight to SVG, and
wrapped by `drawn`: matplotlib cost about 40 ms a panel (ticks, text layout), most of a
page's drawing time, and its import about 0.4 s more.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from validate.arrays import FloatArray

if TYPE_CHECKING:
    from validate.render.svgplot import Plot

# The three torque computations look the same in every figure.
ANALYTIC: dict[str, Any] = {
    "color": "#0072B2",
    "lw": 3.2,
    "ls": "-",
    "alpha": 0.55,
    "label": "analytic (3.14)/(3.21)",
}
RNEA: dict[str, Any] = {"color": "#D55E00", "lw": 1.4, "ls": (0, (6, 3)), "label": "Pinocchio RNEA"}
MUJOCO: dict[str, Any] = {
    "color": "#009E73",
    "lw": 1.6,
    "ls": (0, (1, 2)),
    "label": "MuJoCo mj_inverse",
}
# The book's four named parts of the analytic torque.
PARTS = {
    "accelerating": "#CC79A7",
    "centrifugal": "#E69F00",
    "coriolis": "#56B4E9",
    "gravitational": "#555555",
}
JOINTS = ("#332288", "#AA4499")  # joint 1, joint 2
TOLERANCE: dict[str, Any] = {"color": "#B00020", "lw": 1.2, "ls": (0, (4, 2))}
SWITCH: dict[str, Any] = {"color": "#888888", "lw": 0.8, "ls": ":"}

# At most this many points of a line are drawn (the page must stay small whatever dt);
# beyond it, each bucket keeps its extremes, so peaks (the tracking error's maximum
# among them) stay where they are.
MAX_POINTS = 600


@dataclass(frozen=True)
class SvgFigure:
    """A figure ready for the page.

    Attributes:
        id: Stable HTML id, e.g. "fig-path".
        title: Short heading.
        caption: What the figure shows and what to look for (plain text).
        svg: Inline `<svg>` markup with every internal id prefixed by `id`.
    """

    id: str
    title: str
    caption: str
    svg: str


def drawn(fig_id: str, plot: Plot, *, title: str, caption: str) -> SvgFigure:
    """A figure drawn by :mod:`validate.render.svgplot` (the run page's), under `fig_id`."""
    return SvgFigure(id=fig_id, title=title, caption=caption, svg=plot.svg(fig_id, title))


def plot_indices(*series: FloatArray, max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of the samples to draw: all of them, or each bucket's extremes.

    Args:
        series: Arrays of n samples, each shape (n,) or (n, k); the extremes of every
            column are kept.
        max_points: Upper bound on the number of indices returned.

    Returns:
        Sorted sample indices, shape (m,), m <= max_points, first and last included.
    """
    n = len(series[0])
    if n <= max_points:
        return np.arange(n)
    columns = np.concatenate([np.asarray(s, dtype=float).reshape(n, -1) for s in series], axis=1)
    columns = np.where(np.isfinite(columns), columns, 0.0)
    # Each column contributes its min and max per bucket of `size` samples; the last
    # bucket is padded with the last sample.
    buckets = max(1, (max_points - 2) // (2 * columns.shape[1]))
    size = -(-n // buckets)
    count = -(-n // size)
    padded = np.concatenate([columns, np.repeat(columns[-1:], count * size - n, axis=0)])
    chunks = padded.reshape(count, size, -1)
    start = (np.arange(count) * size)[:, None]
    picked = [start + np.argmin(chunks, axis=1), start + np.argmax(chunks, axis=1)]
    keep = np.concatenate([[0, n - 1], *(np.minimum(p, n - 1).ravel() for p in picked)])
    return np.unique(keep)


def line(ax: Any, x: FloatArray, y: FloatArray, **kwargs: Any) -> None:
    """ax.plot(x, y) through `plot_indices`, so long series are drawn by their extremes."""
    keep = plot_indices(y)
    ax.plot(np.asarray(x)[keep], np.asarray(y)[keep], **kwargs)


_SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def power_of_ten(y: float) -> str:
    """'10⁻⁹' for 1e-9, as plain text (mathtext labels would double the drawing time)."""
    return "10" + f"{round(np.log10(y)):d}".translate(_SUPERSCRIPTS) if y > 0 else ""


def sci(x: float, digits: int = 3) -> str:
    """A number for captions and labels: '4.59 × 10⁻⁷', '0.284', '1 × 10⁻⁹'."""
    x = float(x)
    if x == 0 or not np.isfinite(x) or 1e-3 <= abs(x) < 1e4:
        return f"{x:.{digits}g}"
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa} × 10" + str(int(exponent)).translate(_SUPERSCRIPTS)


def mark_switches(ax: Any, switch_times: tuple[float, ...]) -> None:
    """Dotted vertical lines at the profile's switch times [s]."""
    for ts in switch_times:
        ax.axvline(ts, **SWITCH, zorder=0)


def crossing(t: FloatArray, error: FloatArray, bound: float) -> float | None:
    """When `error` first rises above `bound` [s], linearly between the two rows around
    it (the first row if it starts above); None if it never does."""
    above = np.flatnonzero(np.asarray(error) > bound)
    if not len(above):
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    e0, e1 = float(error[k - 1]), float(error[k])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (bound - e0) / (e1 - e0))


def mark_crossing(ax: Any, t: FloatArray, error: FloatArray, bound: float) -> str:
    """Marks where `error` first crosses `bound` on `ax` (a red triangle on the bound and
    its time); the caption's sentence for it, or "" when it stays within."""
    when = crossing(t, error, bound)
    if when is None:
        return ""
    ax.plot([when], [bound], "v", color=TOLERANCE["color"], ms=7)
    ax.annotate(f"crosses at t = {when:.3g} s", (when, bound), xytext=(6, 6), fontsize=9,
                color=TOLERANCE["color"])  # fmt: skip
    return f" It crosses the tolerance at t = {when:.3g} s (red triangle)."
