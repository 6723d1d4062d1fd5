"""The `track` command: a robot's frame along a straight line, open loop in MuJoCo on
RNEA's torques (one robot), or every arm of example-robot-data (`track --erd all`)."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

from validate import outputs
from validate.app.files import publish, refuse_foreign
from validate.app.terminal import show
from validate.task.track import Track


def track(
    task: Track,
    *,
    package_dirs: tuple[Path, ...],
    out: Path,
    json_path: Path | None,
    report: bool,
    command: str,
    engine: str = "mujoco",
    summary: bool = False,
) -> int:
    """Runs `task` (its robot an example-robot-data name, a URDF path, or "all") on the
    `--engine` choice `engine` (MuJoCo C by default); `summary` (`--summary`) prints one
    robot's title, failing checks and verdict only."""
    from validate.crosscheck import erd
    from validate.engines import engine as engines
    from validate.errors import ValidateError

    # What the task cannot be, whatever is installed, is refused first; then an engine
    # that cannot run here (Warp without its extra), in one line.
    if task.robot == "all" and engines.ENGINES.get(engine) is not engines.DEFAULT:
        raise ValidateError(
            f"track all runs on {engines.DEFAULT.label}: --engine {engine} takes one robot"
        )
    simulator = engines.get(engine)
    if task.robot == "all":
        return _sweep(out=out, json_path=json_path, report=report, command=command)
    urdf = Path(task.robot) if task.robot.endswith(".urdf") else erd.find(task.robot)
    if not urdf.is_file():
        raise ValidateError(f"no URDF at {urdf}: give an example-robot-data name or a URDF path")
    json_path = json_path if json_path is not None else out / f"track-{urdf.stem}.json"
    inputs = [urdf, *([Path(task.model)] if task.model else [])]
    page = refuse_foreign(json_path, inputs=inputs, report=report)
    outputs.ensure_writable_dir(json_path.parent)
    started = datetime.now(UTC)

    from validate import track as pipeline
    from validate.render import terminal, track_page, track_text
    from validate.render.text import verdict_line
    from validate.results import to_json

    result = pipeline.run(task, urdf=urdf, package_dirs=package_dirs, engine=simulator)
    full = track_text.track(result)
    shown = (
        terminal.summary(full.splitlines()[0], result.checks, verdict_line(result.checks))
        if summary
        else full
    )
    return publish(
        json_path, page, to_json(result), passed=result.passed, show=lambda: show(shown),
        draw=lambda at: track_page.page(result, at, json_path=json_path, command=command,
                                        date=started),
    )  # fmt: skip


def _sweep(*, out: Path, json_path: Path | None, report: bool, command: str) -> int:
    from validate import track_sweep
    from validate.render import track_page, track_text
    from validate.results import to_json

    json_path = json_path if json_path is not None else out / "track-erd-all.json"
    page = refuse_foreign(json_path, inputs=[], report=report)
    outputs.ensure_writable_dir(json_path.parent)
    started = datetime.now(UTC)
    found = track_sweep.sweep()
    return publish(
        json_path, page, to_json(found), passed=found.passed,
        show=lambda: show(track_text.sweep(found)),
        draw=lambda at: track_page.sweep_page(found, at, json_path=json_path,
                                              command=command, date=started),
    )  # fmt: skip
