"""The run page's SVG plots: ticks at round numbers, data placed where its axes say."""

from __future__ import annotations

import re

import numpy as np
import pytest

from validate.render import svgdraw
from validate.render.svgplot import Plot


@pytest.mark.parametrize(
    ("lo", "hi", "step"),
    [(0.0, 1.0, 0.2), (-0.43, 0.41, 0.2), (12.0, 128.0, 20.0), (-402.0, 310.0, 100.0)],
)
def test_ticks_are_round_steps_inside_the_range(lo: float, hi: float, step: float) -> None:
    ticks = svgdraw.nice_ticks(lo, hi, most=9)
    assert lo <= ticks[0] and ticks[-1] <= hi and 2 <= len(ticks) <= 9
    assert np.allclose(np.diff(ticks), step)
    assert np.allclose(ticks / step, np.round(ticks / step))


def test_tick_labels_have_the_decimals_of_their_step() -> None:
    assert svgdraw.tick_labels(np.array([0.0, 0.2, 0.4])) == ["0.0", "0.2", "0.4"]
    assert svgdraw.tick_labels(np.array([-5.0, 0.0, 5.0])) == ["−5", "0", "5"]
    assert svgdraw.tick_labels(np.array([0.0, 2.5, 5.0])) == ["0.0", "2.5", "5.0"]


def test_a_line_is_drawn_through_its_data_and_log_axes_break_at_zero() -> None:
    fig = Plot(10.0, 4.0, left=1.0, right=1.0, bottom=1.0, top=1.0)
    (ax,) = fig.subplots()
    ax.set_xlim(0.0, 10.0)
    ax.set_ylim(1e-3, 1e1)
    ax.set_yscale("log")
    ax.plot([0.0, 5.0, 10.0], [1e-3, 0.0, 1e1], color="#123456", label="data")
    ax.legend(loc="center left")
    svg = fig.svg("fig-t", "a test")
    # The panel spans x 72..648 and y 72..216 [pt]; 1e-3 is its bottom, 1e1 its top.
    path = re.search(r'<path d="([^"]+)" fill="none" stroke="#123456"', svg)
    assert path is not None and path.group(1) == "M72 216M648 72"
    assert 'aria-label="a test"' in svg and 'id="fig-t-clip0"' in svg
    assert ">10⁻³<" in svg and ">10¹<" in svg and ">data<" in svg


def test_grey_levels_become_colours() -> None:
    assert svgdraw.grey("0.5") == "#808080" and svgdraw.grey("#0072B2") == "#0072B2"


def test_simplified_lines_stay_within_a_ninth_of_a_point_and_keep_their_breaks() -> None:
    x = np.linspace(0.0, 500.0, 600)
    y = 100.0 + 80.0 * np.sin(x / 60.0)
    y[300] = np.nan  # a break
    points = np.column_stack([x, y])
    kept = svgdraw.simplify(points)
    assert len(kept) < len(points) / 3
    assert np.isnan(kept[:, 1]).sum() == 1
    for part in (slice(0, 300), slice(301, 600)):
        inside = kept[(kept[:, 0] >= x[part][0]) & (kept[:, 0] <= x[part][-1])]
        drawn = np.interp(x[part], inside[:, 0], inside[:, 1])
        # Distance from the drawn segment: the vertical gap times the segment's cosine.
        cosine = 1.0 / np.hypot(1.0, np.gradient(drawn, x[part]))
        assert (np.abs(drawn - y[part]) * cosine).max() <= svgdraw.SIMPLIFY_PT * 1.01
    # The stretch's ends are kept where they were.
    assert kept[0].tolist() == points[0].tolist() and kept[-1].tolist() == points[-1].tolist()
