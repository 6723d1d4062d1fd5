"""Timing and record-keeping shared by the benchmark items (not a timed test).

The machine is shared and noisy, so every comparison is measured side by side: the
compared variants run in the same rounds, in alternating order, and each figure is
the median over rounds. Ratios are ratios of those medians.

Records are plain dicts so that results.json is readable without this code:

    figure:      {"value", "unit", "min", "max", "n"}      value is the median
    ratio:       {"value", "of"}                            e.g. "harness / rollout"
    target:      {"what", "value", "limit", "sense", "met", "missed_by"}
    consistency: {"what", "value", "tolerance", "unit", "passed", "reason"}

An item that cannot run here (the warp item without the warp extra) is
{"available": false, "notes": [why]} with empty figures and ratios.
"""

from __future__ import annotations

import datetime
import math
import os
import platform
import statistics
import time
from collections.abc import Callable
from importlib import metadata
from typing import Any

Record = dict[str, Any]


def interleaved(
    variants: dict[str, Callable[[], object]], *, rounds: int, warmup: int = 1
) -> dict[str, list[float]]:
    """Wall times in [s] of each variant, `rounds` each, run round-robin.

    Odd rounds run the variants in reverse order, so that no variant always follows
    the same one (caches, CPU frequency). `warmup` untimed rounds come first.
    """
    names = list(variants)
    for _ in range(warmup):
        for name in names:
            variants[name]()
    samples: dict[str, list[float]] = {name: [] for name in names}
    for r in range(rounds):
        for name in names if r % 2 == 0 else names[::-1]:
            start = time.perf_counter()
            variants[name]()
            samples[name].append(time.perf_counter() - start)
    return samples


def figure(samples: list[float], *, unit: str = "s", scale: float = 1.0) -> Record:
    """Median, min and max of samples, each multiplied by `scale`."""
    values = [scale * s for s in samples]
    return {
        "value": statistics.median(values),
        "unit": unit,
        "min": min(values),
        "max": max(values),
        "n": len(values),
    }


def rate(samples: list[float], count: int) -> Record:
    """Items per second from wall times of `count` items: count / median time."""
    median = statistics.median(samples)
    return {
        "value": count / median,
        "unit": "states/s",
        "min": count / max(samples),
        "max": count / min(samples),
        "n": len(samples),
    }


def ratio(numerator: float, denominator: float, of: str) -> Record:
    return {"value": numerator / denominator, "of": of}


def target(what: str, value: float, limit: float, *, sense: str) -> Record:
    """A target such as ratio <= 1.3 ("<=") or rate >= 1e7 (">="); missed_by in percent."""
    if sense not in ("<=", ">="):
        raise ValueError(f"sense must be '<=' or '>=', got {sense!r}")
    met = value <= limit if sense == "<=" else value >= limit
    # How far the figure is from the target, as a percentage of the target.
    missed_by = None if met else round(100.0 * abs(value - limit) / limit, 1)
    return {
        "what": what,
        "value": value,
        "limit": limit,
        "sense": sense,
        "met": bool(met),
        "missed_by": missed_by,
    }


def consistency(what: str, value: float, tolerance: float, *, unit: str, reason: str) -> Record:
    """That compared paths computed the same numbers: value <= tolerance, with why."""
    return {
        "what": what,
        "value": float(value),
        "tolerance": tolerance,
        "unit": unit,
        "passed": bool(math.isfinite(value) and value <= tolerance),
        "reason": reason,
    }


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def machine() -> Record:
    """What the figures were measured on, and when."""
    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    return {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "nproc": os.cpu_count(),
        "cpu": _cpu_model(),
        "platform": f"{platform.system()} {platform.release()} {platform.machine()}",
        "python": platform.python_version(),
        "numpy": _version("numpy"),
        "mujoco": _version("mujoco"),
        "pin": _version("pin"),
        "matplotlib": _version("matplotlib"),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        # Set, it makes every run compile the project's own modules afresh (~0.04 s).
        "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE"),
        "loadavg_at_start": [round(x, 2) for x in load],
    }


def print_item(name: str, item: Record) -> None:
    """Each figure, ratio, target and consistency check of one item, one per line."""
    print(f"\n== {name}: {item['title']}")
    for key, value in item.get("size", {}).items():
        print(f"   {key} = {value}")
    for key, f in item.get("figures", {}).items():
        print(
            f"   {key:<44} {f['value']:12.4g} {f['unit']:<9}"
            f" (min {f['min']:.4g}, max {f['max']:.4g}, n = {f['n']})"
        )
    for key, r in item.get("ratios", {}).items():
        print(f"   {key:<44} {r['value']:12.4g}           ({r['of']})")
    for t in item.get("targets", []):
        verdict = "met" if t["met"] else f"MISSED by {t['missed_by']}%"
        print(f"   target: {t['what']} {t['sense']} {t['limit']:g}: {t['value']:.4g}, {verdict}")
    for c in item.get("consistency", []):
        verdict = "ok" if c["passed"] else "DIFFERENT"
        print(
            f"   same numbers: {c['what']}: {c['value']:.3g} {c['unit']}"
            f" <= {c['tolerance']:g}: {verdict}"
        )
    f32 = item.get("float32")
    if f32:
        for dt, c, w in zip(
            f32["dts_s"], f32["mujoco_c_max_ee_error_m"], f32["warp_max_ee_error_m"], strict=True
        ):
            print(f"   max EE error at dt = {1e3 * dt:g} ms: MuJoCo C {c:.3g} m, Warp {w:.3g} m")
        print(
            f"   mjw.inverse vs mj_inverse over {f32['inverse_states']} states: max "
            f"{f32['inverse_max_abs_diff_n_m']:.3g} N*m on torques up to "
            f"{f32['inverse_max_abs_torque_n_m']:.4g} N*m"
        )
    for note in item.get("notes", []):
        print(f"   note: {note}")
