"""JSON has no NaN or infinity: a non-finite measurement is written as null."""

from __future__ import annotations

import math
from typing import Any


def finite(x: float) -> float | None:
    """`x`, or None where it is NaN or infinite."""
    return x if math.isfinite(x) else None


def finite_fields(d: dict[str, Any]) -> dict[str, Any]:
    """`d` with every non-finite float value replaced by None."""
    return {k: (finite(v) if isinstance(v, float) else v) for k, v in d.items()}
