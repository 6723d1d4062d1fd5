"""The `crosscheck` command: one model file (or `--against` a second), or every robot of
example-robot-data (`--erd all`), mj_inverse against RNEA."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

from validate import outputs
from validate.app.files import EXIT_PASS, publish, refuse_foreign
from validate.app.progress import bar
from validate.app.terminal import show, show_checks
from validate.errors import ValidateError


def crosscheck(
    model: Path | None,
    *,
    erd_name: str | None,
    states: int,
    seed: int,
    qd_max: float,
    qdd_max: float,
    atol: float,
    rtol: float | None,
    allow: Sequence[str] | None,
    package_dirs: Sequence[Path],
    out: Path,
    json_path: Path | None,
    report: bool,
    command: str,
    against: Path | None = None,
    paths: Sequence[Path] = (),
    jobs: int = 1,
    summary: bool = False,
) -> int:
    """Cross-checks mj_inverse against RNEA on one model file and writes its JSON (and page).

    Args:
        model: The MJCF or URDF file; None with `erd_name`.
        erd_name: A URDF of example-robot-data by name, instead of `model`.
        against: The file Pinocchio loads instead (e.g. the URDF `model` came from).
        paths: Model files or folders (searched recursively) to sweep into one summary,
            instead of `model`; `jobs` processes cross-check them at once.
        allow: None to judge only what remains after the attribution; else the effects
            the model means to have (also require agreement with only those off).
        Others: as `validate.crosscheck.run` takes them; out, json_path, report and
            command as for :func:`validate.app.run_scenario`.
    """
    from validate import crosscheck as xc
    from validate.crosscheck import erd
    from validate.render import text

    xc.check_options(states, qd_max, qdd_max, atol, rtol)  # before any output
    if model is None and erd_name == "list":
        print("\n".join(sorted(erd.models())))
        return EXIT_PASS
    if model is None and (erd_name == "all" or paths):
        from validate.crosscheck import sweep
        from validate.render import crosscheck_sweep

        if against is not None:
            raise ValidateError("--against compares two files; give one MODEL with it")
        if jobs < 1:
            raise ValidateError(f"--jobs must be at least 1, got {jobs}")
        root, models = sweep.model_files(list(paths)) if paths else (None, None)
        name = "crosscheck-erd-all.json" if not paths else "crosscheck-sweep.json"
        json_path = json_path if json_path is not None else out / name
        page = refuse_foreign(json_path, inputs=[], report=report)
        outputs.ensure_writable_dir(json_path.parent)
        started = datetime.now(UTC)
        with bar("crosscheck --erd all" if not paths else "crosscheck") as progress:
            found = sweep.sweep(
                models=models, root=root, jobs=jobs, progress=progress,
                n=states, seed=seed, qd_max=qd_max, qdd_max=qdd_max, atol=atol, rtol=rtol,
                package_dirs=tuple(package_dirs), allow=None if allow is None else tuple(allow),
            )  # fmt: skip
        return publish(
            json_path, page, found.to_json(), passed=found.passed,
            draw=lambda at: crosscheck_sweep.page(found, at, json_path=json_path,
                                                  command=command, date=started),
            show=lambda: show(crosscheck_sweep.text(found, failing_only=summary)),
        )  # fmt: skip
    if model is None:
        assert erd_name is not None, "give a model file or an example-robot-data name"
        model = erd.find(erd_name)
    json_path = json_path if json_path is not None else out / f"crosscheck-{model.stem}.json"
    page = refuse_foreign(json_path, inputs=[model, *([against] if against else [])], report=report)
    xc.model_format(model)  # refuses a missing or foreign file before any output
    if against is not None:
        xc.model_format(against)
    outputs.ensure_writable_dir(json_path.parent)
    started = datetime.now(UTC)
    result = xc.run(
        model, n=states, seed=seed, qd_max=qd_max, qdd_max=qdd_max, atol=atol, rtol=rtol,
        package_dirs=tuple(package_dirs), allow=None if allow is None else tuple(allow),
        against=against,
    )  # fmt: skip

    def draw(at: Path) -> str:
        from validate.render import crosscheck_page  # jinja2 and the templates: with a page only

        return crosscheck_page.page(result, at, json_path=json_path, command=command, date=started)

    return publish(
        json_path, page, result.to_json(), passed=result.passed, draw=draw,
        show=lambda: show_checks(
            text.crosscheck(result), title=f"crosscheck of {result.model_path}",
            checks=result.checks, verdict=result.verdict(), summary=summary,
        ),
    )  # fmt: skip
