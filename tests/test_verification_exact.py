"""Refinement.dt_for and stops_shrinking on errors of exact arithmetic: C dt^p with known p,
the fallback to the integrator's order, a floor that does not shrink, and each rule at its
edge (a mutation of the fallback's threshold or of the exponent fails one of these)."""

from __future__ import annotations

import math

import pytest

from validate.checks.verification import Refinement, stops_shrinking


def _refinement(observed: float, expected: int = 2) -> Refinement:
    # Errors C dt^2 with C = 1 m/s^2 at dt = 0.04, 0.02, 0.01 s: 1.6e-3, 4e-4, 1e-4 m.
    return Refinement(
        quantity="end-effector error", unit="m", dts=(0.04, 0.02, 0.01),
        errors=(1.6e-3, 4e-4, 1e-4), expected_order=expected, observed_order=observed,
        extrapolated=0.0, floor=1e-12, differences=(1.2e-3, 3e-4),
    )  # fmt: skip


@pytest.mark.parametrize("observed", [2.0, 0.51, 3.0])
def test_dt_for_follows_the_observed_order_above_a_half(observed) -> None:
    """dt0 (tol / e0)^(1/p): at p = 2, 1.6e-5 m (1/100 of e0) is met at 0.04 / 10 s."""
    r = _refinement(observed)
    want = 0.04 * (1.6e-5 / 1.6e-3) ** (1.0 / observed)
    assert r.dt_for(1.6e-5) == pytest.approx(want, rel=1e-14)
    if observed == 2.0:
        assert r.dt_for(1.6e-5) == pytest.approx(0.004, rel=1e-14)


@pytest.mark.parametrize("observed", [0.5, 0.3, 0.0, -1.0, math.nan])
def test_dt_for_falls_back_on_the_integrators_order(observed) -> None:
    """An observed order of 0.5 or less (or none) says nothing of dt: the expected one."""
    for expected, want in ((2, 0.004), (1, 0.0004)):
        r = _refinement(observed, expected)
        assert r.dt_for(1.6e-5) == pytest.approx(want, rel=1e-14), (observed, expected)


def test_dt_for_the_error_itself_is_the_coarsest_step() -> None:
    assert _refinement(2.0).dt_for(1.6e-3) == 0.04


@pytest.mark.parametrize(("order", "edge"), [(1, 0.5), (2, 0.25), (4, 0.0625)])
def test_stops_shrinking_at_half_the_order_on_the_log_scale(order, edge) -> None:
    """From 0.04 to 0.01 s (a factor 4) an error of order p falls by 4^p; the rule's edge is
    4^(p/2): exactly representable, so the edge itself does not stop (the comparison is
    strict) and one ulp above it does."""
    coarse = (0.04, 1.0)
    assert not stops_shrinking(coarse, (0.01, edge), order=order)
    assert stops_shrinking(coarse, (0.01, math.nextafter(edge, 1.0)), order=order)
    assert not stops_shrinking(coarse, (0.01, 4.0**-order), order=order), "order p shrinks"
    assert stops_shrinking(coarse, (0.01, 1.0), order=order), "a floor does not"


def test_stops_shrinking_at_a_halving_second_order() -> None:
    """The rule as docs/checks.md says it: the error at dt/2 more than half that at dt."""
    assert stops_shrinking((0.02, 1e-6), (0.01, 0.51e-6), order=2)
    assert not stops_shrinking((0.02, 1e-6), (0.01, 0.49e-6), order=2)
    assert stops_shrinking((0.02, 1e-6), (0.01, 0.72e-6), order=1)  # sqrt(2): 0.7071
    assert not stops_shrinking((0.02, 1e-6), (0.01, 0.70e-6), order=1)


@pytest.mark.parametrize(
    ("e_c", "e_f"),
    [(math.nan, 1.0), (1.0, math.nan), (math.inf, 1.0), (1.0, math.inf), (0.0, 0.1), (-1.0, 0.1)],
)
def test_stops_shrinking_never_on_errors_that_are_not_finite_and_positive(e_c, e_f) -> None:
    assert not stops_shrinking((0.02, e_c), (0.01, e_f), order=2)


def test_a_diverged_run_is_not_at_roundoff() -> None:
    """NaN order from runs that agree to round-off is 'nothing to converge'; NaN order from
    a run with non-finite values is not, and its check fails."""
    agree = _refinement(math.nan)
    assert agree.at_roundoff
    diverged = Refinement(**{**agree.__dict__, "errors": (1.6e-3, math.nan, 1e-4)})
    assert not diverged.at_roundoff
