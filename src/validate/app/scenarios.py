"""The commands that run a scenario: `example3a` and `run`, `engines`, `convergence`, `list`.

They share one resolution of the options (:func:`_resolve`: the overrides, the model, the
results file and its page) and one rule for a generated model (:func:`_model_kept`).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from validate import outputs
from validate.app.files import EXIT_FAIL, EXIT_PASS, print_written, publish, refuse_foreign, write
from validate.app.progress import bar
from validate.app.terminal import show_checks
from validate.errors import ValidateError
from validate.task.scenario import (
    Scenario,
    default_model_path,
    known_scenarios,
    load_file,
    load_named,
)


def load_scenario(text: str) -> Scenario:
    """A scenario from a TOML file's path, or a shipped scenario's name."""
    by_file = text.endswith(".toml") or Path(text).is_file()
    return load_file(text) if by_file else load_named(text)


def list_scenarios() -> int:
    """Prints the shipped scenarios, one a line: name, profile, title."""
    names = known_scenarios()
    width = max(len(n) for n in names)
    for name in names:
        sc = load_named(name)
        print(f"{name:<{width}}  {sc.profile:<9}  {sc.title}")
    return EXIT_PASS


def run_scenario(
    base: Scenario,
    *,
    model: Path | None,
    elbow: str | None,
    dt: float | None,
    integrator: str | None,
    out: Path,
    json_path: Path | None,
    report: bool,
    command: str,
    generate: bool = False,
    series_path: Path | None = None,
    engine: str = "mujoco",
    summary: bool = False,
) -> int:
    """Runs one scenario end to end and writes its JSON (and page).

    Args:
        base: The scenario, before the command line's overrides.
        model: The MJCF arm; None for the shipped model, or with `generate` for one
            generated from the scenario's [arm] and written next to the results.
        elbow, dt, integrator: Overrides of the scenario's settings (None keeps them).
        out: Output folder.
        json_path: The results file (default: out/NAME.json).
        report: Whether to write the HTML page beside the JSON.
        generate: Generate the model when `model` is None.
        command: The command line, for the page's provenance.
        series_path: Where to write every row of the time series (.npz), or None.
        engine: "mujoco" (MuJoCo C) or "warp" (MuJoCo Warp, the optional extra).
        summary: Print only the verdict and the failing checks (`--summary`).
    """
    # An engine that cannot run (Warp without its extra) is refused first, before anything
    # is read or written, with the install command.
    from validate.engines import engine as engines

    engines.get(engine)
    from validate import pipeline
    from validate.checks import conditioning, convergence
    from validate.render import html, text
    from validate.task import budget, feasibility

    r = _resolve(
        base, model=model, elbow=elbow, dt=dt, integrator=integrator, out=out,
        json_path=json_path, report=report, generate=generate, stem=None,
    )  # fmt: skip
    sc, model_path, json_path, page = r.scenario, r.model_path, r.json_path, r.page
    if series_path is not None:
        others = {"model": model_path, "results file": json_path}
        if page is not None:
            others["report"] = page
        outputs.refuse_foreign_series(series_path, others=others)
    feasibility.check(sc)  # refuses an infeasible task before anything is written
    convergence.require_quick_study(sc.path, sc.arm, sc.dt)  # and one its study could not fit
    budget.refuse_too_fine(sc)  # ... and one too fine for its reruns at dt/2, dt/4
    budget.refuse_beyond_memory(sc)  # ... or for this machine's memory
    # ... or beyond MuJoCo's limits, or held to a bound the open loop makes unmeetable
    conditioning.refuse(sc, generated=r.generated)
    outputs.ensure_writable_dir(json_path.parent)
    if series_path is not None:
        outputs.ensure_writable_dir(series_path.parent)
    with _model_kept(r) as kept:
        started = datetime.now(UTC)
        # A diverging run is a failing run like any other (its stability check fails), so
        # it gets its results, page and model too.
        with bar(sc.name) as progress:
            results = pipeline.run(sc, model_path=model_path, engine=engine, progress=progress)
        # Both outputs are made before either is written, so a failure while drawing cannot
        # leave a new JSON beside an old page; a failing run gets its page too.
        json_text = results.to_json()
        page_text = None
        if page is not None:
            page_text = html.run_page(
                results, page, command=command, date=started, json_path=json_path
            )
        if series_path is not None:  # first: the largest, so the likeliest to fail
            outputs.write_series(series_path, results.series_arrays())
        write(json_path, json_text, page, page_text, then=kept.written)
    show_checks(
        text.run(results), title=results.settings.title, checks=results.checks,
        verdict=text.verdict_line(results.checks), summary=summary,
    )  # fmt: skip
    for warning in results.warnings:
        print(f"warning: {warning}")
    if r.generated:
        print(f"\nwrote {model_path} (generated from the scenario's [arm])")
    print_written(json_path, page)
    if series_path is not None:
        print(f"wrote {series_path} (every row of the time series)")
    return EXIT_PASS if results.passed else EXIT_FAIL


@dataclass(frozen=True)
class _Resolved:
    """A scenario command's inputs and outputs, resolved and refused where foreign.

    Attributes:
        scenario: The scenario with the command line's overrides.
        model_path: The MJCF arm (to be generated when `generated`).
        json_path: The results file. page: The HTML page beside it, or None.
        generated: Whether the model is generated from the scenario's [arm].
    """

    scenario: Scenario
    model_path: Path
    json_path: Path
    page: Path | None
    generated: bool


def _resolve(
    base: Scenario,
    *,
    model: Path | None,
    elbow: str | None,
    dt: float | None,
    integrator: str | None,
    out: Path,
    json_path: Path | None,
    report: bool,
    generate: bool,
    stem: str | None,
) -> _Resolved:
    """The options every scenario command shares (`run`, `example3a`, `engines`), resolved
    the one way: the overrides, the model (given, generated beside the results, or the
    shipped one), the results file (default out/STEM.json, STEM the scenario's name when
    None) and the page; a foreign results file or page is refused here, before any work.
    """
    sc = base.with_options(elbow=elbow, dt=dt, integrator=integrator)
    name = sc.name if stem is None else stem
    json_path = json_path if json_path is not None else out / f"{name}.json"
    generated = generate and model is None
    if model is not None:
        model_path = model
    elif generated:
        model_path = json_path.parent / f"{name}.xml"
        if json_path.resolve() == model_path.resolve():
            raise ValidateError(f"--json {json_path} is where the generated model goes; use .json")
    else:
        model_path = default_model_path()
    page = refuse_foreign(json_path, inputs=[model_path], report=report)
    return _Resolved(sc, model_path, json_path, page, generated)


@dataclass
class _Kept:
    """Set once the results are written: from then on they name the generated model."""

    results_written: bool = False

    def written(self) -> None:
        self.results_written = True


@contextmanager
def _model_kept(r: _Resolved) -> Iterator[_Kept]:
    """Generates the model when `r` says so; removes a new one if the command ends before
    its results are written (refused, stopped by an error or an interrupt). Once written,
    the results name the model, which stays, whether the run passed or failed."""
    from validate.task import modelgen

    new_model = r.generated and not r.model_path.exists()
    kept = _Kept()
    try:
        if r.generated:
            modelgen.write(r.scenario, r.model_path)
        yield kept
    except BaseException:
        if new_model and not kept.results_written:
            r.model_path.unlink(missing_ok=True)
        raise


def engines(
    base: Scenario,
    *,
    model: Path | None,
    elbow: str | None,
    dt: float | None,
    integrator: str | None,
    out: Path,
    json_path: Path | None,
    report: bool,
    command: str,
    summary: bool = False,
) -> int:
    """MuJoCo C and MuJoCo Warp side by side on one scenario; writes its JSON (and page).

    Args: as :func:`run_scenario` takes them; the model is generated from the scenario
    when `model` is None (as `run` does), the results go to out/engines-NAME.json.
    """
    from validate.engines import mujoco_warp

    mujoco_warp.require(what="`engines`")  # first: before anything is read or written
    from validate import sidebyside
    from validate.checks import conditioning, convergence
    from validate.render import html, text
    from validate.task import budget, feasibility

    r = _resolve(
        base, model=model, elbow=elbow, dt=dt, integrator=integrator, out=out,
        json_path=json_path, report=report, generate=True,
        stem=f"engines-{base.name}",
    )  # fmt: skip
    sc = r.scenario
    feasibility.check(sc)
    convergence.require_quick_study(sc.path, sc.arm, sc.dt)  # the sweep's order needs its fit
    budget.refuse_too_fine(sc)  # the sweep goes down to dt/4, as a run's reruns do
    conditioning.refuse_engine_limits(sc, generated=r.generated)  # mjMAXVAL, mjMINVAL
    outputs.ensure_writable_dir(r.json_path.parent)
    with _model_kept(r) as kept:
        started = datetime.now(UTC)
        with bar(f"engines {sc.name}") as progress:
            found = sidebyside.run(sc, model_path=r.model_path, progress=progress)
        page_text = None
        if r.page is not None:
            page_text = html.engines_page(
                found, r.page, json_path=r.json_path, command=command, date=started
            )
        write(r.json_path, found.to_json(), r.page, page_text, then=kept.written)
    show_checks(
        text.engines(found), title=f"MuJoCo C vs MuJoCo Warp: {found.title}",
        checks=found.checks, verdict=text.verdict_line(found.checks), summary=summary,
    )  # fmt: skip
    if r.generated:
        print(f"\nwrote {r.model_path} (generated from the scenario's [arm])")
    print_written(r.json_path, r.page)
    return EXIT_PASS if found.passed else EXIT_FAIL


def convergence(
    *,
    model: Path | None,
    elbow: str | None,
    out: Path,
    json_path: Path | None,
    engine: str = "mujoco",
    report: bool = True,
    command: str = "python -m validate convergence",
    summary: bool = False,
) -> int:
    """Runs the full convergence study of Example 3A and writes its JSON (and page).

    Args:
        model, elbow, out, json_path, report, command: As for :func:`run_scenario`.
        engine: "mujoco" (MuJoCo C) or "warp" (MuJoCo Warp, the optional extra).
    """
    from validate.engines import engine as engines

    engines.get(engine)  # refused first, before anything is read or written
    from validate import pipeline
    from validate.checks import convergence as study
    from validate.render import html, text

    sc = load_named("example3a").with_options(elbow=elbow)
    model_path = model if model is not None else default_model_path()
    json_path = json_path if json_path is not None else out / "convergence.json"
    page = refuse_foreign(json_path, inputs=[model_path], report=report)
    study.require_full_study(sc.path, sc.arm, sc.dt)  # too few steps to fit: before any output
    outputs.ensure_writable_dir(json_path.parent)

    started = datetime.now(UTC)
    with bar("convergence") as progress:
        results = pipeline.convergence_study(
            sc, model_path=model_path, engine=engine, progress=progress
        )
    return publish(
        json_path, page, results.to_json(), passed=results.passed,
        draw=lambda at: html.convergence_page(results, at, json_path=json_path,
                                              command=command, date=started),
        show=lambda: show_checks(
            text.study(results), title=f"Convergence study: {results.title}",
            checks=results.checks, verdict=text.verdict_line(results.checks), summary=summary,
        ),
    )  # fmt: skip
