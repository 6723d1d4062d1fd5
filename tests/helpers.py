"""What the test modules share that is not a fixture: the repository root and the one
numeric comparison (also the `assert_close` fixture of conftest)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def assert_close(actual, expected, *, atol: float, rtol: float, msg: str) -> None:
    """np.testing.assert_allclose that always states both tolerances and what is compared."""
    np.testing.assert_allclose(actual, expected, atol=atol, rtol=rtol, err_msg=msg)
