"""The verdict and the book-style table as plain text, for the terminal."""

from __future__ import annotations

import math

from validate.checks import Check
from validate.results import Results, TableRow

# Column title, unit, how to get the value from a row (degrees for people).
_DEG = 180.0 / math.pi
_TABLE_COLUMNS = (
    ("t", "s", lambda r: r.t, "{:6.2f}"),
    ("y", "m", lambda r: r.y, "{:7.4f}"),
    ("theta1", "deg", lambda r: r.theta1 * _DEG, "{:9.3f}"),
    ("theta2", "deg", lambda r: r.theta2 * _DEG, "{:9.3f}"),
    ("omega1", "deg/s", lambda r: r.omega1 * _DEG, "{:9.3f}"),
    ("omega2", "deg/s", lambda r: r.omega2 * _DEG, "{:9.3f}"),
    ("alpha1", "deg/s2", lambda r: r.alpha1 * _DEG, "{:9.2f}"),
    ("alpha2", "deg/s2", lambda r: r.alpha2 * _DEG, "{:9.2f}"),
    ("tau1", "N*m", lambda r: r.tau1, "{:9.3f}"),
    ("tau2", "N*m", lambda r: r.tau2, "{:9.3f}"),
)


def _value(c: Check) -> str:
    if c.unit in ("violations", "warnings"):
        return f"{c.value:.0f}"
    return f"{c.value:.3g}"


def render(results: Results) -> str:
    """The checks (value, tolerance, unit, verdict, detail) and the book-style table."""
    s, env = results.settings, results.environment
    lines = [
        s.title,
        f"model {env.model_path} (sha256 {env.model_sha256[:12]}), {s.integrator}, "
        f"dt = {s.dt:g} s, elbow {s.elbow}",
        "",
    ]
    width = max(len(c.name) for c in results.checks)
    lines.append(f"  {'check':<{width}}  {'value':>10}  {'tolerance':>10}  {'unit':<10}  verdict")
    for c in results.checks:
        verdict = "PASS" if c.passed else "FAIL"
        lines.append(
            f"  {c.name:<{width}}  {_value(c):>10}  {c.tolerance:>10.3g}  {c.unit:<10}  {verdict}"
        )
        lines.append(f"  {'':<{width}}    {c.detail}")
    t = results.tracking
    lines += [
        "",
        f"tracking error [m]: max {t.max_error_m:.3g}, rms {t.rms_error_m:.3g}, "
        f"final {t.final_error_m:.3g}, max cross-track {t.max_cross_track_m:.3g}, "
        f"max along-track {t.max_along_track_m:.3g}",
        "",
        "Book-style table (analytic, with the model's parameters; angles in degrees; at a "
        "switch, left then right):",
        _table(results.table),
        "",
    ]
    failed = [c.name for c in results.checks if not c.passed]
    n = len(results.checks)
    if failed:
        lines.append(f"FAIL: {len(failed)} of {n} checks failed: {', '.join(failed)}")
    else:
        lines.append(f"PASS: all {n} checks passed")
    return "\n".join(lines)


def _table(rows: tuple[TableRow, ...]) -> str:
    widths = [len(fmt.format(0.0)) for *_, fmt in _TABLE_COLUMNS]
    head = "  ".join(f"{name:>{w}}" for (name, *_), w in zip(_TABLE_COLUMNS, widths, strict=True))
    units = "  ".join(
        f"{'[' + unit + ']':>{w}}" for (_, unit, *_), w in zip(_TABLE_COLUMNS, widths, strict=True)
    )
    body = [
        "  ".join(_number(fmt, get(r)) for _, _, get, fmt in _TABLE_COLUMNS)
        + ("  (" + r.side + ")" if r.side else "")
        for r in rows
    ]
    return "\n".join(["  " + head, "  " + units] + ["  " + b for b in body])


def _number(fmt: str, value: float) -> str:
    """`value` in `fmt`, without the minus sign of a value that rounds to zero (-0.000)."""
    text = fmt.format(value)
    return fmt.format(0.0) if float(text) == 0 else text
