"""What a run costs this machine, judged before it starts: the steps its reruns make
(plan.MAX_STEPS) and the memory it needs (an upper estimate against what is available)."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from validate.errors import ValidateError
from validate.task import plan
from validate.task.scenario import Scenario

# Memory of a run, estimated before it starts: the libraries (~120 MB resident once
# imported, matplotlib for the page included), then per step of the run what the run
# holds at its peak: the plan's states and the three torque computations on them, the
# run and its reruns at dt/2 and dt/4 (7 steps simulated per step of the run), and,
# largest at the end, the energy balances of all three runs (the reruns' at the run's
# step times; ~1.4 kB per step of the run traced at dt = 1e-4 s, 1.6 kB when the reruns'
# energies were kept at all of their states). Rounded up: an estimate that must not be
# short (tests/test_bounded_outputs.py holds a run's traced peak to it). The JSON and
# the page do not grow with the steps (arrays.MAX_ROWS).
BASE_BYTES = 256 * 2**20
BYTES_PER_STEP = 2048
RERUN_FACTOR = 1 + 2 + 4  # steps simulated per step of the run


def refuse_too_fine(scenario: Scenario) -> None:
    """Refuses, before any work, a dt whose rerun at dt/4 would make more than
    plan.MAX_STEPS steps (the run's own grid is judged when the scenario is made).

    Raises:
        ValidateError: with the steps, the limit and the smallest dt the harness runs.
    """
    steps, rerun = round(scenario.path.duration / scenario.dt), plan.FINEST_RERUN
    if rerun * steps > plan.MAX_STEPS:
        finest = rerun * scenario.path.duration / plan.MAX_STEPS
        raise ValidateError(
            f"dt = {scenario.dt:g} s makes {steps:.3g} steps, and its rerun at dt/4 (the "
            f"solution verification) {rerun * steps:.3g}, more than the "
            f"{plan.MAX_STEPS:.0e} the harness runs; choose a dt of at least {finest:.3g} s"
        )


def memory_estimate(scenario: Scenario) -> int:
    """Bytes a run of `scenario` needs at its peak (an upper estimate, see BYTES_PER_STEP)."""
    return BASE_BYTES + BYTES_PER_STEP * round(scenario.path.duration / scenario.dt)


def available_memory() -> int | None:
    """Bytes this process may still take: MemAvailable of /proc/meminfo (else the free
    pages by os.sysconf), less where a cgroup v2 limit (a container's) leaves less; None
    when none of them can be read."""
    found: list[int] = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            kb = [int(line.split()[1]) for line in f if line.startswith("MemAvailable:")]
        found += [1024 * k for k in kb]
    except (OSError, ValueError, IndexError):
        pass
    if not found and hasattr(os, "sysconf"):
        with contextlib.suppress(OSError, ValueError):
            found.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    with contextlib.suppress(OSError, ValueError):
        cgroup = Path("/sys/fs/cgroup")
        limit = (cgroup / "memory.max").read_text().strip()
        if limit != "max":
            found.append(int(limit) - int((cgroup / "memory.current").read_text()))
    return min(found) if found else None


def refuse_beyond_memory(scenario: Scenario) -> None:
    """Refuses, before any work, a run that would need more memory than is available.

    Raises:
        ValidateError: with the estimate, what is available, and the smallest dt that fits.
    """
    available = available_memory()
    need = memory_estimate(scenario)
    if available is None or need <= available:
        return
    steps = round(scenario.path.duration / scenario.dt)
    fit = max(available - BASE_BYTES, BYTES_PER_STEP) // BYTES_PER_STEP
    raise ValidateError(
        f"dt = {scenario.dt:g} s makes {steps:.3g} steps ({RERUN_FACTOR * steps:.3g} simulated "
        f"with the reruns at dt/2 and dt/4), which need about {need / 1e9:.2g} GB of memory, "
        f"and {available / 1e9:.2g} GB is available: choose a dt of at least "
        f"{scenario.path.duration / fit:.2g} s, or free memory"
    )
