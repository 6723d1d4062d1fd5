"""The terminal text of `python -m validate compare`: the versions side by side, the checks
(A, B, the move and its bound), the numbers and robots that differ, one last line."""

from __future__ import annotations

from typing import Any

from validate.compare.evidence import MISSING, MOVED, SAME, Comparison, Row


def _cell(x: Any) -> str:
    if isinstance(x, bool):
        return "PASS" if x else "FAIL"
    if isinstance(x, float):
        return f"{x:.6g}"
    if x is None:
        return "null"
    if isinstance(x, list):
        return ", ".join(map(str, x)) or "-"
    return str(x)


def _side_by_side(title: str, items: tuple[tuple[str, Any, Any], ...]) -> list[str]:
    width = max([len(title), *(len(k) for k, _, _ in items)])
    wa = max([1, *(len(_cell(a)) for k, a, _ in items if k != "model_sha256"), 12])
    lines = [f"  {title:<{width}}  {'A':<{wa}}  B"]
    for key, a, b in items:
        mark = "" if a == b else "   (differs)"
        if key == "model_sha256":  # the first 12 hex digits, as every command prints it
            a, b = (x[:12] if isinstance(x, str) else x for x in (a, b))
        lines.append(f"  {key:<{width}}  {_cell(a):<{wa}}  {_cell(b)}{mark}")
    return lines


def _status(r: Row) -> str:
    if r.status == SAME:
        return "same"
    if r.status == MISSING:
        return f"MISSING ({r.reason})"
    if r.passed_a is not None and r.passed_a != r.passed_b:
        return "VERDICT CHANGED"
    return "MOVED" if r.status == MOVED else "CHANGED"


def _with_verdict(value: Any, passed: bool | None) -> str:
    return _cell(value) if passed is None else f"{_cell(value)} {_cell(passed)}"


def _table(rows: list[Row]) -> list[str]:
    """One row per item: name, A, B, |A - B|, bound, unit, status."""
    width = max(len(r.name) for r in rows)
    wa = max([1, *(len(_with_verdict(r.a, r.passed_a)) for r in rows)])
    wb = max([1, *(len(_with_verdict(r.b, r.passed_b)) for r in rows)])
    lines = [
        f"  {'':<{width}}  {'A':>{wa}}  {'B':>{wb}}  {'|A - B|':>9}  {'bound':>9}  "
        f"{'unit':<10}  status"
    ]
    for r in rows:
        move = "" if r.move is None else f"{r.move:.3g}"
        bound = "" if r.bound is None else f"{r.bound:.3g}"
        lines.append(
            f"  {r.name:<{width}}  {_with_verdict(r.a, r.passed_a):>{wa}}  "
            f"{_with_verdict(r.b, r.passed_b):>{wb}}  {move:>9}  {bound:>9}  {r.unit:<10}  "
            f"{_status(r)}"
        )
    return lines


def comparison(c: Comparison) -> str:
    """Everything compared; the checks in full, the other numbers where they differ."""
    lines = [
        f"compare `{c.command}` of {c.subject}:",
        f"  A = {c.a}",
        f"  B = {c.b}",
        "",
        *_side_by_side("versions", c.versions),
    ]
    if c.settings:
        lines += ["", *_side_by_side("settings that differ", c.settings)]
    checks = [r for r in c.rows if r.section in ("verdict", "check")]
    lines += ["", *_table(checks)]
    others = [r for r in c.rows if r.section not in ("verdict", "check")]
    moved = [r for r in others if r.status != SAME]
    what = "robots' findings" if any(r.section == "robot" for r in others) else "numbers"
    lines += ["", f"{what} beyond the checks: {len(others)} compared, {len(moved)} differ"]
    if moved:
        lines += _table(moved)
    lines += ["", verdict(c)]
    return "\n".join(lines)


def summary(c: Comparison) -> str:
    """`--summary`: what was compared, only the rows that differ (a verdict changed, a
    number moved beyond its bound, an item missing on one side), and the verdict."""
    lines = [f"compare `{c.command}` of {c.subject}:", f"  A = {c.a}", f"  B = {c.b}"]
    if differ := c.differences():
        lines += ["", *_table(differ)]
    return "\n".join([*lines, "", verdict(c)])


def verdict(c: Comparison) -> str:
    """SAME, or DIFFERENT naming the verdicts that changed and the numbers that moved."""
    if c.same:
        return f"SAME: {len(c.rows)} verdicts and numbers within their round-off bounds"
    diff = c.differences()
    changed = [r.name for r in diff if r.status != MOVED]
    moved = [r.name for r in diff if r.status == MOVED]
    parts = []
    if changed:
        parts.append(f"{len(changed)} changed: {', '.join(changed)}")
    if moved:
        parts.append(f"{len(moved)} moved beyond their bound: {', '.join(moved)}")
    return "DIFFERENT: " + "; ".join(parts)
