"""Item 8: `python -m validate track ur5_robot` as a user runs it, against the import floor.

Issue 20 asks that the end-to-end cost of `track --erd ur5_robot` (its page included)
be at most TARGET_RATIO times the import floor of its libraries (bench_process.FLOOR: no
harness can start faster than mujoco, pinocchio and matplotlib import). Each command runs
in a fresh process in a temporary folder, the variants interleaved round by round; the
phases of one in-process run (the inverse kinematics, the whole pipeline, the page) say
where the time goes.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from bench_common import Record, figure, interleaved, ratio, target
from bench_common import consistency as bench_consistency
from bench_process import FLOOR, _command, _warmup

TARGET_RATIO = 3.0
ROBOT = "ur5_robot"
# One run's phases in a fresh process: import, the whole track.run (of it, the inverse
# kinematics of every sample), the JSON, the page.
_PHASES = """
import json, sys, time
from datetime import UTC, datetime
from pathlib import Path
t = [time.perf_counter()]
from validate import track
from validate.crosscheck import erd
from validate.render import track_page
from validate.results import to_json
from validate.robot import ik
from validate.task.track import Track
t.append(time.perf_counter())
spent = [0.0]
solve = ik.solve
def timed(*a, **k):
    s = time.perf_counter(); out = solve(*a, **k); spent[0] += time.perf_counter() - s
    return out
ik.solve = timed
result = track.run(Track(robot=sys.argv[1]), urdf=erd.find(sys.argv[1]))
t.append(time.perf_counter())
to_json(result)
t.append(time.perf_counter())
page = Path(sys.argv[2]) / "track.html"
page.write_text(track_page.page(result, page, json_path=None, command="bench",
                                date=datetime.now(UTC)))
t.append(time.perf_counter())
names = ("import_validate", "track_run", "to_json", "page_draw")
out = dict(zip(names, (b - a for a, b in zip(t, t[1:]))))
out["inverse_kinematics"] = spent[0]
print(json.dumps(out))
"""


def end_to_end(*, runs: int) -> Record:
    """Median wall time of `track ur5_robot` (page included) and without its page, vs the
    import floor; the phases of in-process runs; the two commands' results must agree."""
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        commands = {
            "import_floor": FLOOR,
            "track": ("-m", "validate", "track", ROBOT, "--out", str(cwd / "full")),
            "track_no_report": (
                "-m", "validate", "track", ROBOT, "--no-report", "--out", str(cwd / "bare"),
            ),
        }  # fmt: skip
        variants = {name: _command(args, cwd) for name, args in commands.items()}
        samples = interleaved(variants, rounds=runs, warmup=_warmup(runs))
        phases: dict[str, list[float]] = {}
        for _ in range(max(1, runs // 2)):
            printed = _command(("-c", _PHASES, ROBOT, str(cwd)), cwd)().strip().splitlines()
            for name, seconds in json.loads(printed[-1]).items():
                phases.setdefault(f"phase_{name}", []).append(seconds)
        full, bare = (
            json.loads((cwd / d / f"track-{ROBOT}.json").read_text()) for d in ("full", "bare")
        )
    figures = {name: figure(s) for name, s in samples.items()}
    figures |= {name: figure(s) for name, s in phases.items()}
    e2e, floor = figures["track"]["value"], figures["import_floor"]["value"]
    return {
        "title": f"python -m validate track {ROBOT} vs the import floor",
        "size": {"runs": runs, "report": True, "floor": " ".join(FLOOR), "robot": ROBOT},
        "figures": figures,
        "ratios": {
            "track_over_floor": ratio(e2e, floor, "track / import_floor"),
            "report_share": ratio(
                e2e - figures["track_no_report"]["value"], e2e, "(track - no_report) / track"
            ),
            "inverse_kinematics_share": ratio(
                figures["phase_inverse_kinematics"]["value"],
                figures["phase_track_run"]["value"],
                "phase_inverse_kinematics / phase_track_run",
            ),
        },
        "targets": [target("track / import_floor", e2e / floor, TARGET_RATIO, sense="<=")],
        "consistency": [
            bench_consistency(
                "|max_error_m with the page - without it|",
                abs(full["max_error_m"] - bare["max_error_m"]),
                0.0,
                unit="m",
                reason="one computation on two paths: the page only reads the results",
            ),
        ],
        "notes": [],
    }
