"""`track`'s terminal text: what was run, the checks, the verdict, and the sweep's rows."""

from __future__ import annotations

from typing import TYPE_CHECKING

from validate.render.text import checks_table, verdict_line

if TYPE_CHECKING:
    # Annotations only: the track module imports the engines.
    from validate.track_results import TrackResults, TrackSettings
    from validate.track_sweep import TrackSweep


def _vector(x: tuple[float, ...]) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in x) + ")"


def held(equations: str) -> str:
    """What the inverse kinematics does with the orientation, by its equations."""
    return "orientation held" if equations == "pose" else "orientation as the joints give it"


def engine(s: TrackSettings) -> str:
    """The engine that simulated, with its version, precision and device."""
    name = {"mujoco": "MuJoCo C", "warp": "MuJoCo Warp"}.get(s.engine, s.engine)
    version = f" {s.engine_version}" if s.engine_version else ""
    return f"{name}{version} ({s.precision}, {s.device})"


def track(r: TrackResults) -> str:
    """The header (robot, frame, line, redundancy, feasibility), checks and verdict."""
    s, f = r.settings, r.feasibility
    lines = [
        f"track {s.robot}: frame {s.frame} from {_vector(s.start)} m by {_vector(s.move)} m in "
        f"{s.duration:g} s ({s.profile}), {held(s.equations)}",
        f"  URDF {s.urdf} (sha256 {r.urdf_sha256[:12]})",
        f"  simulated {s.model} (sha256 {r.environment.model_sha256[:12]}) by {engine(s)}, "
        f"{s.integrator}, dt = {s.dt:g} s; controls: {s.controls}",
        f"  q0 = {_vector(s.q0)}; inverse kinematics of the {s.equations} by "
        f"{', '.join(s.active)}" + (f"; locked: {', '.join(s.locked)}" if s.locked else ""),
        f"  feasible: sigma_min >= {f.sigma_min:.3g}, {f.limit_margin:.3g} from the nearest "
        f"limit ({f.limit_joint}), {100 * f.effort_share:.0f} % of the effort limit, "
        f"{100 * f.velocity_share:.0f} % of the velocity limit; "
        f"peak torque {f.peak_torque:.4g} N*m",
        f"  parity with the URDF: {r.parity_verdict}",
        *(f"  note: {n}" for n in r.notes),
        "",
        *checks_table(r.checks),
        "",
        verdict_line(r.checks),
    ]
    return "\n".join(lines)


def sweep(found: TrackSweep) -> str:
    """One row per robot: its verdict, tracking error and order, or the refusal's reason."""
    width = max(len(row.robot) for row in found.rows)
    lines = [f"  {'robot':<{width}}  verdict   tracking [m]  order  detail"]
    for row in found.rows:
        error = f"{row.max_error_m:.3g}" if row.max_error_m is not None else "-"
        order = f"{row.observed_order:.2f}" if row.observed_order is not None else "-"
        lines.append(
            f"  {row.robot:<{width}}  {row.verdict:<8}  {error:>12}  {order:>5}  {row.detail}"
        )
    counts = found.counts
    lines += [
        "",
        f"{counts['PASS']} PASS, {counts['FAIL']} FAIL, {counts['REFUSED']} REFUSED of "
        f"{len(found.rows)} arms",
    ]
    return "\n".join(lines)
