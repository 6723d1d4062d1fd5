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


def _runs(d12: float, d23: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three runs whose largest differences are d12 (dt vs dt/2) and d23 (dt/2 vs dt/4)."""
    e3 = LIMIT
    e2 = e3 + np.array([d23, 0.0])
    return e2 + np.array([0.0, d12]), e2, e3


FLOOR = 1e-10


@pytest.mark.parametrize(
    ("d12", "d23", "said"),
    [
        (
            6.6e-10,
            4.1e-11,
            "at dt/2 and dt/4 differ by 4.1e-11 J, those at dt and dt/2 by 6.6e-10 J",
        ),
        (
            4.1e-11,
            6.6e-10,
            "at dt and dt/2 differ by 4.1e-11 J, those at dt/2 and dt/4 by 6.6e-10 J",
        ),
    ],
)
def test_one_pair_at_round_off_is_not_called_all_three(d12: float, d23: float, said: str) -> None:
    """Example 3A at --dt 0.0025: the energy residual's reruns at dt/2 and dt/4 are within
    the floor, the run at dt is not. No order is observed, and the detail says which pair
    is at round-off, not that all three runs are."""
    r = verification.refine(_runs(d12, d23), quantity="energy residual", unit="J", dts=DTS,
                            expected_order=4, floor=FLOOR)  # type: ignore[arg-type]  # fmt: skip
    assert r.at_roundoff and r.differences == pytest.approx((d12, d23), rel=1e-5)
    c = verification.order_check("order", r)
    assert c.passed and c.value == 0.0
    assert said in c.detail and "round-off floor 1e-10 J" in c.detail, c.detail
    assert "three runs" not in c.detail and "nothing is left to converge" not in c.detail


def test_all_three_runs_at_round_off_are_said_to_be() -> None:
    r = verification.refine(_runs(5e-11, 4e-11), quantity="energy residual", unit="J", dts=DTS,
                            expected_order=4, floor=FLOOR)  # type: ignore[arg-type]  # fmt: skip
    c = verification.order_check("order", r)
    assert r.at_roundoff and c.passed and c.value == 0.0
    assert c.detail.startswith("the three runs (dt = 0.1, 0.05, 0.025 s) differ by no more than")
    assert "nothing is left to converge" in c.detail
