"""`track`'s pages: one robot's run, and the sweep over example-robot-data's arms."""

from __future__ import annotations

import dataclasses
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

from validate import provenance
from validate.render import track_figures, track_text
from validate.render.html import checks_page, environment, json_link, libraries
from validate.render.terminal import short_paths

if TYPE_CHECKING:
    from validate.track_results import TrackResults
    from validate.track_sweep import TrackSweep


def page(
    r: TrackResults, path: Path, *, json_path: Path | None, command: str, date: datetime
) -> str:
    """The run's page, as HTML for writing at `path` beside (and linking to) the JSON."""
    return checks_page(
        "track.html.j2", r, path, json_path=json_path, command=command, date=date,
        libraries=libraries(r.environment, engine=_engine(r)),
        r=r,
        s=r.settings,
        engine=track_text.engine(r.settings),
        orientation=track_text.held(r.settings.equations),
        tolerance=r.tracking_tolerance_m,
        figures=track_figures.figures(r),
    )  # fmt: skip


def sweep_page(
    found: TrackSweep, path: Path, *, json_path: Path | None, command: str, date: datetime
) -> str:
    """The sweep's page: one row per arm, failures first; example-robot-data's paths
    shown from the package, as on the terminal."""
    order = {"FAIL": 0, "REFUSED": 1, "PASS": 2}
    rows = [
        dataclasses.replace(row, detail=short_paths(row.detail))
        for row in sorted(found.rows, key=lambda row: order[row.verdict])
    ]
    return (
        environment()
        .get_template("track_sweep.html.j2")
        .render(
            s=found,
            rows=rows,
            counts=found.counts,
            dated=True,
            environment=found.environment,
            libraries=libraries(found.environment),
            provenance=provenance.collect(command=command, date=date),
            json_href=json_link(path, json_path) if json_path is not None else None,
        )
    )


def _engine(r: TrackResults) -> tuple[str, str] | None:
    """MuJoCo Warp and its version, when it simulated (MuJoCo C is among the libraries)."""
    return ("MuJoCo Warp", r.settings.engine_version) if r.settings.engine == "warp" else None
