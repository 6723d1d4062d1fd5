"""Solution verification (checks/verification.py): the observed order and the Richardson
extrapolation of three runs at dt, dt/2 and dt/4, on errors whose limit is known."""

from __future__ import annotations

import numpy as np
import pytest

from validate.checks import verification

# A run's error sampled on the coarse grid: 50 rows of (x, y), a limit that does not
# vanish (an error of the model's physics) and a discretization error of one sign.
ROWS = np.linspace(0.0, 1.0, 50)
LIMIT = np.stack([0.3 + 0.2 * np.sin(3 * ROWS), -0.1 + 0.05 * ROWS], axis=1)
SHAPE = np.stack([1.0 + ROWS**2, 0.5 - ROWS], axis=1)
DTS = (0.1, 0.05, 0.025)
# The extrapolation is a few additions and one division of numbers of size <= 1: its
# round-off is a few eps of the largest of them, far under what a wrong divisor leaves
# behind: 1/2^p instead of 1/(2^p - 1) misses the limit by C (dt/4)^p / 2^p, 5e-8 m here
# at p = 4 (C up to 2, dt/4 = 0.025 s).
ROUNDOFF = 1e-14


def _refined(order: int, limit: np.ndarray) -> verification.Refinement:
    runs = tuple(limit + SHAPE * h**order for h in DTS)
    return verification.refine(
        runs, quantity="error", unit="m", dts=DTS, expected_order=order, floor=0.0
    )  # type: ignore[arg-type]


def _size(x: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(x, axis=1)))


@pytest.mark.parametrize("order", [1, 2, 4])
def test_extrapolation_of_exact_power_law_errors_is_the_limit(order: int, assert_close) -> None:
    """e(h) = L + C h^p at h, h/2, h/4: Richardson's y* is L to round-off, and the
    observed order is p."""
    r = _refined(order, LIMIT)
    assert_close(r.extrapolated, _size(LIMIT), atol=ROUNDOFF, rtol=0,
                 msg=f"extrapolation of an order-{order} error to dt -> 0")  # fmt: skip
    assert_close(r.observed_order, order, atol=ROUNDOFF * 1e3, rtol=0,
                 msg="log2 of the ratio of differences, each an exact power of 2")  # fmt: skip
    assert r.errors == tuple(_size(LIMIT + SHAPE * h**order) for h in DTS)


@pytest.mark.parametrize("order", [1, 2, 4])
def test_a_pure_discretization_error_extrapolates_to_zero(order: int) -> None:
    """An integrator's error alone (L = 0) vanishes as dt -> 0, however large at dt."""
    r = _refined(order, np.zeros_like(LIMIT))
    assert r.extrapolated <= ROUNDOFF, (order, r.extrapolated)
    assert r.errors[0] > 1e6 * ROUNDOFF
