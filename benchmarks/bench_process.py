"""Items 4 and 5: whole commands as a user runs them, each in a fresh Python process.

Item 4 sets `python -m validate example3a` against the import floor
`python -c "import mujoco, pinocchio, matplotlib"`: no harness can start faster than
its libraries import. Item 5 times the convergence study.
Every command runs in a new temporary folder, with this interpreter and environment.

Side by side with a baseline (`--baseline REV`, by default BASELINE_REV, the tree before
issue 21's item 9): its `src/` is exported with `git archive` and run with this
interpreter and `PYTHONPATH` pointing at it, in the same interleaved rounds as today's
tree, so the report's drawing is compared with today's in one run on one machine load.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from bench_common import Record, figure, interleaved, ratio, target
from bench_common import consistency as bench_consistency

TARGET_RATIO = 2.5
TARGET_SECONDS = 3.0
TARGET_CONVERGENCE_SECONDS = 2.0
TARGET_DRAW = 1.0 / 3.0  # issue 21, item 9: the page drawn in a third of the baseline's time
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
# main before issue 21's item 9 (the run page's figures drawn by matplotlib): the tree
# the report's drawing is compared with. `bench.py --baseline none` measures no baseline.
BASELINE_REV = "a9ff43f"
# Where example3a's time goes, phase by phase, in a fresh process (as the CLI runs them;
# the interpreter's own start-up is not in any phase). The report's imports are those of
# the tree measured (argv[2]): today's page imports no matplotlib, the baseline's did.
# It also prints whether drawing the page loaded matplotlib.figure, and the page's figure
# ids and captions (each of the baseline's must be on today's page, word for word).
_PHASES = """
import importlib, json, re, sys, time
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
for name in filter(None, sys.argv[2].split(",")):
    importlib.import_module(name)
t.append(time.perf_counter())
page = Path(sys.argv[1]) / "example3a.html"
page_text = html.run_page(results, page, command="bench", date=datetime.now(UTC), json_path=None)
outputs.write_atomic(page, page_text)
t.append(time.perf_counter())
names = ("import_validate", "pipeline_run", "to_json", "import_report_modules", "report_draw")
out = dict(zip(names, (b - a for a, b in zip(t, t[1:]))))
out["matplotlib"] = "matplotlib.figure" in sys.modules
out["figures"] = re.findall(
    r'<figure id="([^"]+)".*?<figcaption>(.*?)</figcaption>', page_text, re.S)
print(json.dumps(out))
"""
# The modules each tree's report draws with, beyond `validate.render.html`'s.
_REPORT_MODULES = {
    "today": "jinja2",
    "baseline": "jinja2,matplotlib.figure,matplotlib.backends.backend_svg",
}
# Lines of `python -X importtime`: "import time: self [us] | cumulative [us] | name".
_IMPORTTIME = re.compile(r"import time:\s+(\d+) \|\s+(\d+) \| ( *)(\S+)")


def _command(
    args: tuple[str, ...], cwd: Path, *, ok: tuple[int, ...] = (0,), tree: Path | None = None
) -> Callable[[], str]:
    """`python args` in `cwd`; with `tree`, the harness imported from tree/src instead."""
    env = None if tree is None else {**os.environ, "PYTHONPATH": str(tree / "src")}

    def run() -> str:
        done = subprocess.run(
            [sys.executable, *args], cwd=cwd, capture_output=True, text=True, check=False,
            env=env,
        )  # fmt: skip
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


def baseline_tree(rev: str, into: Path) -> Path | None:
    """`src/` and `models/` of `rev` exported into `into`, or None without git or `rev`."""
    repo = Path(__file__).resolve().parents[1]
    into.mkdir(parents=True, exist_ok=True)
    try:
        archive = subprocess.run(
            ["git", "-C", str(repo), "archive", rev, "src", "models"],
            capture_output=True, check=True, timeout=60,
        )  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(into)], input=archive.stdout, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return into


def _phases(cwd: Path, *, runs: int, trees: dict[str, Path | None]) -> tuple[dict, dict]:
    """Median time [s] of each phase of example3a over `runs` fresh processes per tree
    (the trees alternating), and what each tree's last run said of its page."""
    times: dict[str, list[float]] = {}
    said: dict[str, dict] = {}
    for r in range(runs):
        for label, tree in list(trees.items())[:: 1 if r % 2 == 0 else -1]:
            script = ("-c", _PHASES, str(cwd), _REPORT_MODULES[label])
            printed = json.loads(_command(script, cwd, tree=tree)().strip().splitlines()[-1])
            said[label] = {k: printed.pop(k) for k in ("matplotlib", "figures")}
            suffix = "" if label == "today" else f"_{label}"
            for name, seconds in printed.items():
                times.setdefault(f"phase_{name}{suffix}", []).append(seconds)
    return {name: figure(s) for name, s in times.items()}, said


def end_to_end(*, runs: int, baseline: str | None = BASELINE_REV) -> Record:
    """Item 4: median wall time of example3a (report included) vs the floor, and its
    phases; with `baseline`, example3a and its phases of that tree too, side by side."""
    notes = []
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        tree = baseline_tree(baseline, cwd / "baseline") if baseline else None
        if baseline and tree is None:
            notes.append(f"baseline {baseline} not measured: git archive failed")
        commands = {
            "import_floor": FLOOR,
            "example3a": ("-m", "validate", "example3a", "--out", str(cwd / "full")),
            "example3a_no_report": (
                "-m", "validate", "example3a", "--no-report", "--out", str(cwd / "bare"),
            ),
            "import_floor_with_report_modules": REPORT_FLOOR,
        }  # fmt: skip
        variants = {name: _command(args, cwd) for name, args in commands.items()}
        if tree is not None:
            base_out = ("-m", "validate", "example3a", "--out", str(cwd / "base"))
            variants["example3a_baseline"] = _command(base_out, cwd, tree=tree)
        samples = interleaved(variants, rounds=runs, warmup=_warmup(runs))
        outputs = sorted(p.name for p in (cwd / "full").iterdir())
        profile = import_profile(commands["example3a"], cwd)
        trees = {"today": None} | ({"baseline": tree} if tree is not None else {})
        phases, said = _phases(cwd, runs=runs, trees=trees)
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
    targets = [
        target("example3a / import_floor", e2e / floor, TARGET_RATIO, sense="<="),
        target("example3a [s]", e2e, TARGET_SECONDS, sense="<="),
    ]
    consistency = [
        bench_consistency(
            "drawing today's page loads matplotlib.figure (1) or not (0)",
            float(said["today"]["matplotlib"]), 0.0, unit="",
            reason="the run page's figures are written by render/svgplot",
        ),
    ]  # fmt: skip
    if tree is not None:
        draw, draw_base = (figures[f"phase_report_draw{k}"]["value"] for k in ("", "_baseline"))
        ratios |= {
            "report_draw_over_baseline": ratio(
                draw, draw_base, "phase_report_draw / phase_report_draw_baseline"
            ),
            "example3a_over_baseline": ratio(
                e2e, figures["example3a_baseline"]["value"], "example3a / example3a_baseline"
            ),
            "example3a_baseline_over_floor": ratio(
                figures["example3a_baseline"]["value"], floor, "example3a_baseline / import_floor"
            ),
        }
        targets.append(
            target(
                "phase_report_draw / phase_report_draw_baseline",
                draw / draw_base,
                TARGET_DRAW,
                sense="<=",
            )
        )
        today = set(map(tuple, said["today"]["figures"]))
        missing = [f for f in said["baseline"]["figures"] if tuple(f) not in today]
        consistency.append(
            bench_consistency(
                "baseline's figures (id and caption) not on today's page",
                float(len(missing)), 0.0, unit="figures",
                reason="every figure the baseline drew is drawn, its caption word for word",
            )
        )  # fmt: skip
    return {
        "title": "python -m validate example3a vs the import floor",
        "size": {
            "runs": runs,
            "report": True,
            "outputs": outputs,
            "floor": " ".join(FLOOR),
            "baseline": baseline if tree is not None else None,
        },
        "figures": figures,
        "ratios": ratios,
        "targets": targets,
        "consistency": consistency,
        "import_profile_ms": profile,
        "notes": notes,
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
