"""Figures mark where an error first crosses its bound (issue 21: "figures mark where the
bound is crossed"), at the time interpolated between the rows around it."""

from __future__ import annotations

import numpy as np

from validate.render.figures import crossing


def test_the_crossing_is_interpolated_between_the_rows_around_it() -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0])
    assert crossing(t, np.array([0.0, 1.0, 3.0, 5.0]), 2.0) == 1.5
    assert crossing(t, np.array([3.0, 1.0, 0.0, 0.0]), 2.0) == 0.0  # starts above
    assert crossing(t, np.array([0.0, 1.0, 2.0, 1.0]), 2.0) is None  # at the bound: within
    assert crossing(t, np.array([0.0, np.nan, 1.0, 1.0]), 2.0) is None
