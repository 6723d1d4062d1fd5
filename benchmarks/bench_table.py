"""The README's performance table, rendered from a results.json (`bench.py --table`)."""

from __future__ import annotations

from bench_common import Record


def _number(x: float) -> str:
    """Four significant digits; powers of ten outside [0.01, 10^4)."""
    if x == 0:
        return "0"
    if 1e-2 <= abs(x) < 1e3:
        return f"{x:.4g}"
    if 1e3 <= abs(x) < 1e4:
        return f"{x:.0f}"
    mantissa, exponent = f"{x:.3e}".split("e")
    return f"{float(mantissa):.4g}e{int(exponent)}"


def _targets_by_name(item: Record) -> dict[str, Record]:
    return {t["what"].split(" [")[0]: t for t in item.get("targets", [])}


def _verdict(t: Record | None) -> str:
    if t is None:
        return ""
    limit = f"{t['sense']} {_number(t['limit'])}"
    return f"{limit}: met" if t["met"] else f"{limit}: **missed by {t['missed_by']}%**"


def markdown(results: Record) -> str:
    """Machine and date, then one row per figure and ratio, with each target's verdict."""
    m = results["machine"]
    lines = [
        f"Measured {m['date']} on {m['nproc']} x {m['cpu']} ({m['platform']}), Python "
        f"{m['python']}, numpy {m['numpy']}, mujoco {m['mujoco']}, pin {m['pin']}, "
        f"matplotlib {m['matplotlib']}; OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE']}, "
        f"PYTHONDONTWRITEBYTECODE={m.get('PYTHONDONTWRITEBYTECODE')}; "
        f"load average {m['loadavg_at_start'][0]} at the start, "
        f"{m['loadavg_at_end'][0]} at the end. Medians of interleaved rounds.",
        "",
        "| item | figure | median | target |",
        "|---|---|---|---|",
    ]
    for name, item in results["items"].items():
        targets = _targets_by_name(item)
        for key, f in item["figures"].items():
            lines.append(
                f"| {name} | {key} | {_number(f['value'])} {f['unit']} | "
                f"{_verdict(targets.get(key))} |"
            )
        by_of = {t["what"]: t for t in item.get("targets", [])}
        for key, r in item["ratios"].items():
            lines.append(
                f"| {name} | {key} = {r['of']} | {_number(r['value'])} | "
                f"{_verdict(by_of.get(r['of']))} |"
            )
    return "\n".join(lines)
