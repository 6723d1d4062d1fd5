"""Writing a :mod:`validate.render.svgplot` figure's panels as SVG elements.

Units are points from the figure's top left corner. Text is `<text>`; its width is
estimated (no font metrics), 0.6 em a character, DejaVu Sans's average, which only places
legends and axis labels.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from validate.arrays import FloatArray

# A panel is a validate.render.svgplot.Axes, typed Any here: svgplot imports this module.
Axes = Any

FONT = "'DejaVu Sans', Verdana, Arial, Helvetica, sans-serif"
_EM = 0.6  # estimated width of a character, in font sizes
SIMPLIFY_PT = 1.0 / 9.0  # what a point may move by when a line is simplified [pt]
_GRID, _TICK, _PAD = "#e4e4e4", 3.5, 3.5  # grid colour; tick length and label pad [pt]
_SUP = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_MARKERS = {  # unit shapes (radius 1) of the markers the figures use
    "o": None,
    "s": "M-1 -1H1V1H-1Z",
    "D": "M0 -1.3L1.3 0L0 1.3L-1.3 0Z",
    "^": "M0 -1.2L1.1 0.8H-1.1Z",
    "v": "M0 1.2L1.1 -0.8H-1.1Z",
    "x": "M-1 -1L1 1M-1 1L1 -1",
    "_": "M-1 0H1",
}


def esc(text: str) -> str:
    return (
        text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")
    )


def num(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".")


def text(
    x: float,
    y: float,
    s: str,
    *,
    size: float = 10.0,
    anchor: str = "start",
    color: str = "#000000",
    bold: bool = False,
    rotate: bool = False,
    va: str = "baseline",
    angle: float = 0.0,
) -> str:
    """One `<text>` (lines split at newlines); va 'top', 'center' or 'baseline' at y;
    turned by 90° (`rotate`) or by `angle` [deg], counter-clockwise about (x, y)."""
    lines = s.split("\n")
    shift = {"top": 0.8, "center": 0.35 - 0.6 * (len(lines) - 1), "baseline": 0.0}[va]
    y0 = y + shift * size
    spans = "".join(
        f'<tspan x="{num(x)}" y="{num(y0 + 1.2 * size * k)}">{esc(line)}</tspan>'
        for k, line in enumerate(lines)
    )
    turn = f' transform="rotate(-90 {num(x)} {num(y)})"' if rotate else ""
    if angle:
        turn = f' transform="rotate({num(-angle)} {num(x)} {num(y)})"'
    weight = ' font-weight="bold"' if bold else ""
    return (
        f'<text font-size="{num(size)}" text-anchor="{anchor}" fill="{color}"{weight}{turn}>'
        f"{spans}</text>"
    )


def grey(color: str) -> str:
    """matplotlib's grey levels ('0.72') as SVG colours; other colours as they are."""
    try:
        level = round(255 * float(color))
    except ValueError:
        return color
    return f"#{level:02x}{level:02x}{level:02x}"


def width(s: str, size: float) -> float:
    return _EM * size * max(len(line) for line in s.split("\n"))


def dashes(ls: Any, lw: float) -> str:
    """matplotlib's line styles, dashes scaled by the line width as matplotlib does."""
    pattern = (
        {"-": (), ":": (1.0, 1.65), "--": (3.7, 1.6)}.get(ls) if isinstance(ls, str) else ls[1]
    )
    if not pattern:
        return ""
    return f' stroke-dasharray="{",".join(num(d * lw) for d in pattern)}"'


def nice_ticks(lo: float, hi: float, *, most: int = 9) -> FloatArray:
    """Round-number ticks inside [lo, hi] (steps 1, 2, 2.5, 5 × 10^k), at most `most`."""
    if not hi > lo:
        return np.array([lo])
    raw = (hi - lo) / (most - 1)
    decade = 10.0 ** math.floor(math.log10(raw))
    step = next(m * decade for m in (1, 2, 2.5, 5, 10) if m * decade >= raw * (1 - 1e-9))
    first = math.ceil(lo / step - 1e-9)
    ticks = (first + np.arange(math.floor(hi / step + 1e-9) - first + 1)) * step
    return np.where(np.abs(ticks) < step * 1e-9, 0.0, ticks)


def tick_labels(ticks: FloatArray) -> list[str]:
    """Ticks written with the decimals their step needs; a true minus sign."""
    step = float(np.min(np.diff(ticks))) if len(ticks) > 1 else 1.0
    digits = max(0, -math.floor(math.log10(step) + 1e-9)) if step > 0 else 0
    scaled = step * 10**digits
    if len(ticks) > 1 and abs(scaled - round(scaled)) > 1e-6:  # 2.5 × 10^k steps
        digits += 1
    return [f"{t:.{digits}f}".replace("-", "−") for t in ticks]


def _scale(a: Axes, name: str) -> tuple[Any, tuple[float, float]]:
    """Data to page for one axis, and its limits."""
    if name == "x" and a.share and a.lim["x"] is None:
        lo, hi = a.limits("x", np.concatenate([b._data(0) for b in a.share]))
    else:
        lo, hi = a.limits(name)
    x, y, w, h = a.box
    if a.log[name]:
        lo_t, hi_t = math.log10(lo), math.log10(hi)
        fwd = lambda v: np.log10(np.where(np.asarray(v, float) > 0, v, np.nan))  # noqa: E731
    else:
        lo_t, hi_t = lo, hi
        fwd = lambda v: np.asarray(v, float)  # noqa: E731
    span = (hi_t - lo_t) or 1.0
    if name == "x":
        return (lambda v: x + (fwd(v) - lo_t) / span * w), (lo, hi)
    return (lambda v: y + h - (fwd(v) - lo_t) / span * h), (lo, hi)


def _equalise(a: Axes) -> None:
    """Equal scales on x and y: the range of the less crowded axis grows about its middle."""
    (x0, x1), (y0, y1) = a.limits("x"), a.limits("y")
    per = max((x1 - x0) / a.box[2], (y1 - y0) / a.box[3])
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    a.lim["x"] = (cx - per * a.box[2] / 2, cx + per * a.box[2] / 2)
    a.lim["y"] = (cy - per * a.box[3] / 2, cy + per * a.box[3] / 2)


def _ticks(a: Axes, name: str, lim: tuple[float, float]) -> tuple[list[float], list[str]]:
    given = a.ticks[name]
    if given is not None:
        return given
    lo, hi = min(lim), max(lim)
    if a.log[name]:
        d0, d1 = math.ceil(math.log10(lo) - 1e-9), math.floor(math.log10(hi) + 1e-9)
        stride = max(1, math.ceil((d1 - d0 + 1) / 6))
        decades = list(range(d0, d1 + 1, stride))
        return [10.0**d for d in decades], ["10" + str(d).translate(_SUP) for d in decades]
    values = nice_ticks(lo, hi, most=9 if name == "x" else 7)
    return [float(v) for v in values], tick_labels(values)


def simplify(points: FloatArray, tol: float = SIMPLIFY_PT) -> FloatArray:
    """The fewest points whose polyline stays within `tol` [pt] of every given point
    (Douglas–Peucker, run by stretches between breaks): matplotlib's path.simplify did the
    like at 1/9 px. A smaller page, the same picture; breaks (not finite) are kept."""
    finite = np.isfinite(points).all(axis=1)
    keep = np.logical_not(finite).copy()
    edges = np.flatnonzero(np.diff(np.concatenate([[0], finite.astype(int), [0]])))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        stack = [(int(start), int(stop) - 1)]
        keep[start] = keep[stop - 1] = True
        while stack:
            i, j = stack.pop()
            if j - i < 2:
                continue
            chord, inner = points[j] - points[i], points[i + 1 : j] - points[i]
            span = float(np.hypot(*chord))
            if span > 0:  # distance from the chord, else from its one point
                dist = np.abs(chord[0] * inner[:, 1] - chord[1] * inner[:, 0]) / span
            else:
                dist = np.hypot(inner[:, 0], inner[:, 1])
            k = int(np.argmax(dist))
            if dist[k] > tol:
                keep[i + 1 + k] = True
                stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return points[keep]


def _path(points: FloatArray) -> str:
    """Polyline 'M x y L ...', broken where a point is not finite."""
    out, pen = [], "M"
    for px, py in np.round(simplify(points), 2).tolist():
        if math.isfinite(px) and math.isfinite(py):
            out.append(f"{pen}{num(px)} {num(py)}")
            pen = "L"
        else:
            pen = "M"
    return "".join(out)


def _marker(kind: str, px: float, py: float, d: dict[str, Any]) -> str:
    r = d["ms"] / 2
    paint = f'fill="{d["mfc"]}" stroke="{d["mec"]}" stroke-width="{num(d["mew"])}"'
    if kind in "x_":
        paint = f'fill="none" stroke="{d["color"]}" stroke-width="{num(d["mew"] * 1.5)}"'
    if _MARKERS.get(kind) is None:
        return f'<circle cx="{num(px)}" cy="{num(py)}" r="{num(r)}" {paint}/>'
    shape = _MARKERS[kind]
    return (
        f'<path d="{shape}" transform="translate({num(px)} {num(py)}) scale({num(r)})" '
        f'{paint} vector-effect="non-scaling-stroke"/>'
    )


def _stroke(d: dict[str, Any]) -> str:
    alpha = f' stroke-opacity="{d["alpha"]}"' if d["alpha"] < 1 else ""
    return (
        f'fill="none" stroke="{d["color"]}" stroke-width="{num(d["lw"])}"{alpha}'
        f' stroke-linecap="{d["cap"]}"{dashes(d["ls"], d["lw"])}'
    )


def handle(x: float, y: float, d: dict[str, Any]) -> str:
    """A legend's sample of the line style `d`, 20 pt long, centred at y."""
    out = ""
    if "bars" in d:  # a swatch
        return (
            f'<rect x="{num(x + 4)}" y="{num(y - 4)}" width="12" height="8" fill="{d["color"]}"/>'
        )
    if d["line"]:
        out = f'<path d="M{num(x)} {num(y)}h20" {_stroke(d)}/>'
    if d["marker"]:
        out += _marker(d["marker"], x + 10, y, d)
    return out


def panel(a: Axes, clip: str) -> str:
    if a.off:
        return ""
    if a.equal:
        _equalise(a)
    sx, xlim = _scale(a, "x")
    sy, ylim = _scale(a, "y")
    x, y, w, h = a.box
    rect = f'x="{num(x)}" y="{num(y)}" width="{num(w)}" height="{num(h)}"'
    out = [f'<clipPath id="{clip}"><rect {rect}/></clipPath>']
    xt, xl = _ticks(a, "x", xlim)
    yt, yl = _ticks(a, "y", ylim)
    xs = [float(v) for v in sx(xt)]
    ys = [float(v) for v in sy(yt)]
    grid = "".join(f"M{num(px)} {num(y)}v{num(h)}" for px in xs if x - 0.1 <= px <= x + w + 0.1)
    grid += "".join(f"M{num(x)} {num(py)}h{num(w)}" for py in ys if y - 0.1 <= py <= y + h + 0.1)
    marks = "".join(f"M{num(px)} {num(y + h)}v{_TICK}" for px in xs if x - 0.1 <= px <= x + w + 0.1)
    marks += "".join(f"M{num(x)} {num(py)}h-{_TICK}" for py in ys if y - 0.1 <= py <= y + h + 0.1)
    out.append(f'<path d="{grid}" stroke="{_GRID}" stroke-width="0.6" fill="none"/>')
    lines = []
    for _, _, d in sorted(a.items, key=lambda item: item[0]):
        xy = d["xy"]
        if "bars" in d:
            lines.append(_bars(d, sx, sy, y + h if a.log["y"] else float(sy(0.0))))
            continue
        if d.get("span") == "x":
            pts = np.array([[x, float(sy(xy[0, 1]))], [x + w, float(sy(xy[0, 1]))]])
        elif d.get("span") == "y":
            pts = np.array([[float(sx(xy[0, 0])), y], [float(sx(xy[0, 0])), y + h]])
        else:
            pts = np.column_stack([sx(xy[:, 0]), sy(xy[:, 1])])
        if d["line"]:
            lines.append(f'<path d="{_path(pts)}" {_stroke(d)}/>')
        if d["marker"]:
            ok = np.isfinite(pts).all(axis=1) & (pts[:, 0] >= x - 1) & (pts[:, 0] <= x + w + 1)
            lines += [_marker(d["marker"], px, py, d) for px, py in pts[ok].tolist()]
    out.append(f'<g clip-path="url(#{clip})">' + "".join(lines) + "</g>")
    out.append(
        f'<path d="M{num(x)} {num(y)}V{num(y + h)}H{num(x + w)}{marks}" stroke="#000000" '
        'stroke-width="0.8" fill="none"/>'
    )
    shown = [(px, s) for px, s in zip(xs, xl, strict=True) if x - 0.1 <= px <= x + w + 0.1]
    if a.xticklabels and a.xrotation:
        out += [
            text(px, y + h + _TICK + _PAD, s, anchor="end", va="top", angle=a.xrotation)
            for px, s in shown
        ]
    elif a.xticklabels:
        out += [text(px, y + h + _TICK + _PAD, s, anchor="middle", va="top") for px, s in shown]
    rows = [(py, s) for py, s in zip(ys, yl, strict=True) if y - 0.1 <= py <= y + h + 0.1]
    out += [text(x - _TICK - _PAD, py, s, anchor="end", va="center") for py, s in rows]
    if a.xlabel and a.xticklabels:
        out.append(text(x + w / 2, y + h + _TICK + _PAD + 14, a.xlabel, anchor="middle", va="top"))
    if a.ylabel:
        deep = max((width(s, 10) for _, s in rows), default=0.0)
        out.append(
            text(x - _TICK - 2 * _PAD - deep - 3, y + h / 2, a.ylabel, anchor="middle", rotate=True)
        )
    if a.title:
        out.append(text(x, y - 6, a.title, size=10.5, bold=True))
    for s, (nx, ny), how in a.notes:
        dx, dy = how["offset"]
        anchor = {"left": "start", "right": "end", "center": "middle"}[how["ha"]]
        va = {"bottom": "baseline"}.get(how["va"], how["va"])
        out.append(
            text(
                float(sx(nx)) + dx,
                float(sy(ny)) - dy,
                s,
                size=how["size"],
                anchor=anchor,
                color=how["color"],
                va=va,
            )
        )
    if a.legend_at:
        out.append(_legend(a, sx, sy))
    return "\n".join(out)


def _bars(d: dict[str, Any], sx: Any, sy: Any, base: float) -> str:
    """The bars of `d` as one path, each from the page's y `base` up to its top."""
    centres, tops, wide = d["bars"]
    left, right, top = sx(centres - wide / 2), sx(centres + wide / 2), sy(tops)
    rects = "".join(
        f"M{num(x0)} {num(base)}V{num(y1)}H{num(x1)}V{num(base)}Z"
        for x0, x1, y1 in zip(left.tolist(), right.tolist(), top.tolist(), strict=True)
        if math.isfinite(y1)
    )
    return f'<path d="{rects}" fill="{d["color"]}" stroke="none"/>'


def _legend(a: Axes, sx: Any, sy: Any) -> str:
    entries = [d for _, _, d in a.items if d["label"]]
    size = 9.0
    x, y, w, h = a.box
    heights = [1.25 * size * (d["label"].count("\n") + 1) + 3 for d in entries]
    box_w = 28 + max(width(d["label"], size) for d in entries)
    box_h = sum(heights)
    if a.legend_at == "right":
        lx, ly = x + w + 0.02 * w, y + h / 2 - box_h / 2
    elif a.legend_at == "above":
        lx, ly = x + w - box_w, y - box_h - 2
    else:  # "best": the corner over the fewest data points
        pts = np.concatenate(
            [
                np.column_stack([sx(d["xy"][:, 0]), sy(d["xy"][:, 1])])
                for _, _, d in a.items
                if "span" not in d
            ]
        )
        corners = [
            (x + w - box_w - 6, y + 6),
            (x + 6, y + 6),
            (x + 6, y + h - box_h - 6),
            (x + w - box_w - 6, y + h - box_h - 6),
        ]

        def crowd(c: tuple[float, float]) -> int:
            inside = (pts[:, 0] >= c[0]) & (pts[:, 0] <= c[0] + box_w)
            return int((inside & (pts[:, 1] >= c[1]) & (pts[:, 1] <= c[1] + box_h)).sum())

        lx, ly = min(corners, key=crowd)
    out, top = [], ly
    for d, hh in zip(entries, heights, strict=True):
        first = top + 0.5 * (size + 3) + 1
        label_y = first + 0.6 * size * d["label"].count("\n")  # the first line's middle at `first`
        out.append(
            handle(lx, first, d) + text(lx + 26, label_y, d["label"], size=size, va="center")
        )
        top += hh
    return "<g>" + "".join(out) + "</g>"
