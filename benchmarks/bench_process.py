"""Items 4 and 5: whole commands as a user runs them, each in a fresh Python process.

Item 4 sets `python -m validate example3a` against the import floor
`python -c "import mujoco, pinocchio, matplotlib"`: no harness can start faster than
its libraries import. Item 5 times the convergence study.
Every command runs in a new temporary folder, with this interpreter and environment.
"""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from bench_common import Record, figure, interleaved, ratio, target

TARGET_RATIO = 2.5
TARGET_SECONDS = 3.0
TARGET_CONVERGENCE_SECONDS = 2.0
# The libraries the harness imports (matplotlib for the report, where it is installed).
FLOOR_MODULES = tuple(
    m for m in ("mujoco", "pinocchio", "matplotlib") if importlib.util.find_spec(m) is not None
)
FLOOR = ("-c", "import " + ", ".join(FLOOR_MODULES))
# What the report imports beyond the floor's bare `import matplotlib`: the figure and SVG
# backend modules, and the page template engine.
REPORT_FLOOR = (
    "-c",
    "import mujoco, pinocchio, matplotlib.figure, matplotlib.backends.backend_svg, jinja2",
)
# Where example3a's time goes, phase by phase, in a fresh process (as the CLI runs them;
# the interpreter's own start-up is not in any phase).
_PHASES = """
import json, sys, time
from datetime import UTC, datetime
from pathlib import Path
t = [time.perf_counter()]
from validate import pipeline
from validate import outputs
from validate.render import html
from validate.task import scenario
t.append(time.perf_counter())
results = pipeline.run(scenario.load_named("example3a"), model_path=scenario.default_model_path())
t.append(time.perf_counter())
results.to_json()
t.append(time.perf_counter())
import jinja2, matplotlib.figure, matplotlib.backends.backend_svg
t.append(time.perf_counter())
page = Path(sys.argv[1]) / "example3a.html"
page_text = html.run_page(results, page, command="bench", date=datetime.now(UTC), json_path=None)
outputs.write_atomic(page, page_text)
t.append(time.perf_counter())
names = ("import_validate", "pipeline_run", "to_json", "import_report_modules", "report_draw")
print(json.dumps(dict(zip(names, (b - a for a, b in zip(t, t[1:]))))))
"""
# Lines of `python -X importtime`: "import time: self [us] | cumulative [us] | name".
_IMPORTTIME = re.compile(r"import time:\s+(\d+) \|\s+(\d+) \| ( *)(\S+)")


def _command(args: tuple[str, ...], cwd: Path, *, ok: tuple[int, ...] = (0,)) -> Callable[[], str]:
    def run() -> str:
        done = subprocess.run(
            [sys.executable, *args], cwd=cwd, capture_output=True, text=True, check=False
        )
        if done.returncode not in ok:
            raise RuntimeError(
                f"{' '.join(args)} exited {done.returncode}: {done.stderr.strip()[-500:]}"
            )
        return done.stdout + done.stderr

    return run


def _warmup(runs: int) -> int:
    # One untimed round fills the page cache; a single quick run skips it.
    return 1 if runs > 1 else 0


def import_profile(args: tuple[str, ...], cwd: Path, *, top: int = 8) -> dict[str, float]:
    """Cumulative import time [ms] of the top-level modules a command imports, largest first."""
    stderr = _command(("-X", "importtime", *args), cwd)()
    totals: dict[str, float] = {}
    for self_us, cumulative_us, indent, name in _IMPORTTIME.findall(stderr):
        del self_us
        if not indent:  # a module imported by the command itself, not by another module
            totals[name] = totals.get(name, 0.0) + int(cumulative_us) / 1e3
    ranked = sorted(totals.items(), key=lambda kv: -kv[1])[:top]
    return {name: round(ms, 1) for name, ms in ranked}


def _phases(cwd: Path, *, runs: int) -> dict[str, Record]:
    """Median time [s] of each phase of example3a over `runs` fresh processes."""
    times: dict[str, list[float]] = {}
    for _ in range(runs):
        printed = _command(("-c", _PHASES, str(cwd)), cwd)()
        for name, seconds in json.loads(printed.strip().splitlines()[-1]).items():
            times.setdefault(f"phase_{name}", []).append(seconds)
    return {name: figure(s) for name, s in times.items()}


def end_to_end(*, runs: int) -> Record:
    """Item 4: median wall time of example3a (report included) vs the floor, and its phases."""
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        commands = {
            "import_floor": FLOOR,
            "example3a": ("-m", "validate", "example3a", "--out", str(cwd / "full")),
            "example3a_no_report": (
                "-m", "validate", "example3a", "--no-report", "--out", str(cwd / "bare"),
            ),
            "import_floor_with_report_modules": REPORT_FLOOR,
        }  # fmt: skip
        samples = interleaved(
            {name: _command(args, cwd) for name, args in commands.items()},
            rounds=runs,
            warmup=_warmup(runs),
        )
        outputs = sorted(p.name for p in (cwd / "full").iterdir())
        profile = import_profile(commands["example3a"], cwd)
        phases = _phases(cwd, runs=runs)
    figures = {name: figure(s) for name, s in samples.items()} | phases
    e2e, floor = figures["example3a"]["value"], figures["import_floor"]["value"]
    bare = figures["example3a_no_report"]["value"]
    ratios = {
        "example3a_over_floor": ratio(e2e, floor, "example3a / import_floor"),
        "report_share": ratio(e2e - bare, e2e, "(example3a - no_report) / example3a"),
        "example3a_over_floor_with_report_modules": ratio(
            e2e,
            figures["import_floor_with_report_modules"]["value"],
            "example3a / import_floor_with_report_modules",
        ),
    }
    return {
        "title": "python -m validate example3a vs the import floor",
        "size": {
            "runs": runs,
            "report": True,
            "outputs": outputs,
            "floor": " ".join(FLOOR),
        },
        "figures": figures,
        "ratios": ratios,
        "targets": [
            target("example3a / import_floor", e2e / floor, TARGET_RATIO, sense="<="),
            target("example3a [s]", e2e, TARGET_SECONDS, sense="<="),
        ],
        "consistency": [],
        "import_profile_ms": profile,
        "notes": [],
    }


def _study_in_process() -> Callable[[], object]:
    """The study alone, without start-up: pipeline.convergence_study in this process."""
    from validate import pipeline
    from validate.task import scenario

    example = scenario.load_named("example3a")
    model_path = scenario.default_model_path()
    return lambda: pipeline.convergence_study(example, model_path=model_path)


def convergence(*, runs: int) -> Record:
    """Item 5: the convergence study's wall time."""
    title = "python -m validate convergence (every integrator and dt of the study)"
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        # Exit 1 means a check of the study failed; its time still counts.
        study = _command(("-m", "validate", "convergence", "--out", tmp), cwd, ok=(0, 1))
        samples = interleaved(
            {
                "convergence": study,
                "import_floor": _command(FLOOR, cwd),
                "study_in_process": _study_in_process(),
            },
            rounds=runs,
            warmup=_warmup(runs),
        )
    figures = {name: figure(s) for name, s in samples.items()}
    wall = figures["convergence"]["value"]
    return {
        "title": title,
        "available": True,
        "size": {"runs": runs},
        "figures": figures,
        "ratios": {
            "convergence_over_floor": ratio(
                wall, figures["import_floor"]["value"], "convergence / import_floor"
            ),
            "study_share": ratio(
                figures["study_in_process"]["value"], wall, "study_in_process / convergence"
            ),
        },
        "targets": [target("convergence [s]", wall, TARGET_CONVERGENCE_SECONDS, sense="<=")],
        "consistency": [],
        "notes": [],
    }
