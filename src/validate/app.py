"""One function per command: resolve the inputs, run, render, write the outputs, print.

The CLI (:mod:`validate.__main__`) parses arguments and calls these. Each returns the
exit status, 0 when every check passes and 1 when any fails, and raises
:class:`~validate.errors.ValidateError` for bad input before it writes anything.
Heavy imports (MuJoCo, Pinocchio, matplotlib) happen inside, once the arguments are known
to be sane, so refusals stay fast.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from validate import outputs
from validate.errors import ValidateError
from validate.task.scenario import (
    Scenario,
    default_model_path,
    known_scenarios,
    load_file,
    load_named,
)

EXIT_PASS, EXIT_FAIL, EXIT_BAD_INPUT = 0, 1, 2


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
    """
    if engine == "warp":
        # Refused first, before anything is read or written, with the install command.
        from validate.engines import mujoco_warp

        mujoco_warp.require()
    from validate import pipeline
    from validate.checks import convergence
    from validate.render import html, text
    from validate.task import feasibility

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
    pipeline.refuse_too_fine(sc)  # ... and one too fine for its reruns at dt/2, dt/4
    pipeline.refuse_beyond_memory(sc)  # ... or for this machine's memory
    outputs.ensure_writable_dir(json_path.parent)
    if series_path is not None:
        outputs.ensure_writable_dir(series_path.parent)
    with _model_kept(r) as kept:
        started = datetime.now(UTC)
        # A diverging run is a failing run like any other (its stability check fails), so
        # it gets its results, page and model too.
        results = pipeline.run(sc, model_path=model_path, engine=engine)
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
        outputs.write_atomic(json_path, json_text)
        kept.results_written = True
        if page is not None and page_text is not None:
            outputs.write_atomic(page, page_text)
    print(text.run(results))
    for warning in results.warnings:
        print(f"warning: {warning}")
    if r.generated:
        print(f"\nwrote {model_path} (generated from the scenario's [arm])")
    _print_written(json_path, page)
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
        model_path = json_path.parent / f"{sc.name}.xml"
        if json_path.resolve() == model_path.resolve():
            raise ValidateError(f"--json {json_path} is where the generated model goes; use .json")
    else:
        model_path = default_model_path()
    outputs.refuse_foreign_results(json_path, inputs=[model_path])
    page = outputs.page_path(json_path) if report else None
    if page is not None:
        outputs.refuse_foreign_page(page)
    return _Resolved(sc, model_path, json_path, page, generated)


@dataclass
class _Kept:
    """Set once the results are written: from then on they name the generated model."""

    results_written: bool = False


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
) -> int:
    """MuJoCo C and MuJoCo Warp side by side on one scenario; writes its JSON (and page).

    Args: as :func:`run_scenario` takes them; the model is generated from the scenario
    when `model` is None (as `run` does), the results go to out/engines-NAME.json.
    """
    from validate.engines import mujoco_warp

    mujoco_warp.require(what="`engines`")  # first: before anything is read or written
    from validate import sidebyside
    from validate.checks import convergence
    from validate.render import html, text
    from validate.task import feasibility

    r = _resolve(
        base, model=model, elbow=elbow, dt=dt, integrator=integrator, out=out,
        json_path=json_path, report=report, generate=True,
        stem=f"engines-{base.name}",
    )  # fmt: skip
    sc = r.scenario
    feasibility.check(sc)
    convergence.require_quick_study(sc.path, sc.arm, sc.dt)  # the sweep's order needs its fit
    outputs.ensure_writable_dir(r.json_path.parent)
    with _model_kept(r) as kept:
        started = datetime.now(UTC)
        found = sidebyside.run(sc, model_path=r.model_path)
        page_text = None
        if r.page is not None:
            page_text = html.engines_page(
                found, r.page, json_path=r.json_path, command=command, date=started
            )
        _write(r.json_path, found.to_json(), r.page, page_text)
        kept.results_written = True
    print(text.engines(found))
    if r.generated:
        print(f"\nwrote {r.model_path} (generated from the scenario's [arm])")
    _print_written(r.json_path, r.page)
    return EXIT_PASS if found.passed else EXIT_FAIL


def convergence(
    *,
    model: Path | None,
    elbow: str | None,
    out: Path,
    json_path: Path | None,
    engine: str = "mujoco",
) -> int:
    """Runs the full convergence study of Example 3A and writes its JSON.

    Args:
        model, elbow, out, json_path: As for :func:`run_scenario`.
        engine: "mujoco" (MuJoCo C) or "warp" (MuJoCo Warp, the optional extra).
    """
    if engine == "warp":
        # Refused first, before anything is read or written, with the install command.
        from validate.engines import mujoco_warp

        mujoco_warp.require()
    from validate import pipeline
    from validate.checks import convergence as study
    from validate.render import text

    sc = load_named("example3a").with_options(elbow=elbow)
    model_path = model if model is not None else default_model_path()
    json_path = json_path if json_path is not None else out / "convergence.json"
    outputs.refuse_foreign_results(json_path, inputs=[model_path])
    study.require_full_study(sc.path, sc.arm, sc.dt)  # too few steps to fit: before any output
    outputs.ensure_writable_dir(json_path.parent)

    results = pipeline.convergence_study(sc, model_path=model_path, engine=engine)

    outputs.write_atomic(json_path, results.to_json())
    print(text.study(results))
    _print_written(json_path, None)
    return EXIT_PASS if results.passed else EXIT_FAIL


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
) -> int:
    """Cross-checks mj_inverse against RNEA on one model file and writes its JSON (and page).

    Args:
        model: The MJCF or URDF file; None with `erd_name`.
        erd_name: A URDF of example-robot-data by name, instead of `model`.
        against: The file Pinocchio loads instead (e.g. the URDF `model` came from).
        allow: None to judge only what remains after the attribution; else the effects
            the model means to have (also require agreement with only those off).
        Others: as `validate.crosscheck.run` takes them; out, json_path, report and
            command as for :func:`run_scenario`.
    """
    from validate import crosscheck as xc
    from validate.crosscheck import erd
    from validate.render import html, text

    xc.check_options(states, qd_max, qdd_max, atol, rtol)  # before any output
    if model is None and erd_name == "list":
        print("\n".join(sorted(erd.models())))
        return EXIT_PASS
    if model is None and erd_name == "all":
        from validate.crosscheck import sweep

        json_path = json_path if json_path is not None else out / "crosscheck-erd-all.json"
        outputs.refuse_foreign_results(json_path, inputs=[])
        page = outputs.page_path(json_path) if report else None
        if page is not None:
            outputs.refuse_foreign_page(page)
        outputs.ensure_writable_dir(json_path.parent)
        started = datetime.now(UTC)
        found = sweep.sweep(
            n=states, seed=seed, qd_max=qd_max, qdd_max=qdd_max, atol=atol, rtol=rtol,
            package_dirs=tuple(package_dirs), allow=None if allow is None else tuple(allow),
        )  # fmt: skip
        page_text = None
        if page is not None:
            page_text = html.crosscheck_sweep_page(
                found, page, json_path=json_path, command=command, date=started
            )
        _write(json_path, found.to_json(), page, page_text)
        print(sweep.text(found))
        _print_written(json_path, page)
        return EXIT_PASS if found.passed else EXIT_FAIL
    if model is None:
        assert erd_name is not None, "give a model file or an example-robot-data name"
        model = erd.find(erd_name)
    json_path = json_path if json_path is not None else out / f"crosscheck-{model.stem}.json"
    outputs.refuse_foreign_results(json_path, inputs=[model, *([against] if against else [])])
    page = outputs.page_path(json_path) if report else None
    if page is not None:
        outputs.refuse_foreign_page(page)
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
    page_text = None
    if page is not None:
        page_text = html.crosscheck_page(
            result, page, json_path=json_path, command=command, date=started
        )
    _write(json_path, result.to_json(), page, page_text)
    print(text.crosscheck(result))
    _print_written(json_path, page)
    return EXIT_PASS if result.passed else EXIT_FAIL


def _write(json_path: Path, json_text: str, page: Path | None, page_text: str | None) -> None:
    """Writes the results, then the page. Both are made before this is called, so a failure
    while drawing cannot leave a new JSON beside an old page."""
    outputs.write_atomic(json_path, json_text)
    if page is not None and page_text is not None:
        outputs.write_atomic(page, page_text)


def _print_written(json_path: Path, page: Path | None) -> None:
    print(f"\nwrote {json_path}")
    if page is not None:
        print(f"wrote {page}")
