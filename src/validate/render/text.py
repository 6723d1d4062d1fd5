"""Every command's terminal text: one table of checks, one verdict line, and each command's
own numbers (the book-style table, the convergence study's errors, the cross-check's gap)."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING

from validate.checks.check import Check
from validate.checks.tolerances_float32 import FLOAT32_FIT_MARGIN
from validate.render.crosscheck_finding import finding
from validate.render.table import TABLE_COLUMNS
from validate.render.typeset import plain_over, plain_pair
from validate.results import IdentifiedArm, Results, StudyResults, TableRow

if TYPE_CHECKING:
    # Annotations only: the cross-check imports Pinocchio, which the other commands'
    # text must not load.
    from validate.crosscheck import Crosscheck, Gap
    from validate.crosscheck.kinematics import Kinematics
    from validate.sidebyside import SideBySide


def _cells(c: Check) -> tuple[str, str, str]:
    """A check's value, tolerance and verdict: a failing value beside its tolerance in
    the page's notation (render/typeset: both plain or both with powers of ten) with how
    many times over it is; a passing one in 3 significant digits, as the JSON's readers
    and the tests read them."""
    if c.unit in ("violations", "warnings"):
        value, tolerance = f"{c.value:.0f}", f"{c.tolerance:.3g}"
    elif c.passed:
        value, tolerance = f"{c.value:.3g}", f"{c.tolerance:.3g}"
    else:
        value, tolerance = plain_pair(c.value, c.tolerance)
    ratio = plain_over(c.value, c.tolerance)
    verdict = "PASS" if c.passed else f"FAIL{'  ' + ratio if ratio else ''}"
    return value, tolerance, verdict


def checks_table(checks: Sequence[Check]) -> list[str]:
    """One row per check (name, value, tolerance, unit, verdict), its detail beneath."""
    width = max(len(c.name) for c in checks)
    lines = [f"  {'check':<{width}}  {'value':>10}  {'tolerance':>10}  {'unit':<10}  verdict"]
    for c in checks:
        value, tolerance, verdict = _cells(c)
        lines.append(f"  {c.name:<{width}}  {value:>10}  {tolerance:>10}  {c.unit:<10}  {verdict}")
        lines.append(f"  {'':<{width}}    {c.detail}")
    return lines


def verdict_line(checks: Sequence[Check]) -> str:
    """PASS: all N checks passed, or FAIL: k of N checks failed, naming each."""
    failed = [c.name for c in checks if not c.passed]
    if failed:
        return f"FAIL: {len(failed)} of {len(checks)} checks failed: {', '.join(failed)}"
    return f"PASS: all {len(checks)} checks passed"


def run(results: Results) -> str:
    """The checks (value, tolerance, unit, verdict, detail) and the book-style table."""
    s, env = results.settings, results.environment
    header = (
        f"model {env.model_path} (sha256 {env.model_sha256[:12]}), {s.integrator}, "
        f"dt = {s.dt:g} s, elbow {s.elbow}"
    )
    if s.model_options_replaced:
        header += (
            f"; the model's own <option> integrator {s.model_integrator} and timestep "
            f"{s.model_timestep:g} s are replaced by the run's"
        )
    lines = [s.title, header, _identified(results.identified), ""]
    lines += checks_table(results.checks)
    t = results.tracking
    lines += [
        "",
        f"tracking error [m]: max {t.max_error_m:.3g}, rms {t.rms_error_m:.3g}, "
        f"final {t.final_error_m:.3g}, max cross-track {t.max_cross_track_m:.3g}, "
        f"max along-track {t.max_along_track_m:.3g}",
        "",
        "Book-style table (analytic, with the model's parameters; angles in degrees; at a "
        "switch, left then right):",
        _table(results.table),
        "",
        verdict_line(results.checks),
    ]
    return "\n".join(lines)


def _identified(found: IdentifiedArm) -> str:
    """The arm read from the model, in one line: l1, l2, g, and the bodies of m1 and m2."""
    a = found.arm

    def bodies(counts_as: str) -> str:
        carriers = found.carriers(counts_as)
        if len(carriers) == 1:
            return f"body '{carriers[0].body}' on link {carriers[0].joint}"
        return " + ".join(f"'{b.body}' {b.mass:.6g} kg on link {b.joint}" for b in carriers)

    line = (
        f"identified arm (the model at theta = 0): l1 = {a.l1:.6g} m, l2 = {a.l2:.6g} m, "
        f"g = {a.g:.6g} m/s^2; m1 = {a.m1:.6g} kg at joint 2 ({bodies('m1') or 'no body'}); "
        f"m2 = {a.m2:.6g} kg at the end effector ({bodies('m2') or 'no body'})"
    )
    if still := found.carriers("neither"):
        line += "; on joint 1's axis (never moves): " + ", ".join(
            f"'{b.body}' {b.mass:.6g} kg" for b in still
        )
    return line


def _table(rows: tuple[TableRow, ...]) -> str:
    head = "  ".join(f"{c.key:>{c.width}}" for c in TABLE_COLUMNS)
    units = "  ".join(f"{'[' + c.unit.replace('^', '') + ']':>{c.width}}" for c in TABLE_COLUMNS)
    body = [
        "  ".join(
            _number(f"{{:{c.width}.{c.decimals}f}}", getattr(r, c.key) * c.scale)
            for c in TABLE_COLUMNS
        )
        + ("  (" + r.side + ")" if r.side else "")
        for r in rows
    ]
    return "\n".join(["  " + head, "  " + units] + ["  " + b for b in body])


def _number(fmt: str, value: float) -> str:
    """`value` in `fmt`, without the minus sign of a value that rounds to zero (-0.000)."""
    text = fmt.format(value)
    return fmt.format(0.0) if float(text) == 0 else text


def study(results: StudyResults) -> str:
    """The error table, the orders and the checks, as terminal text."""
    s = results.study
    head = "".join(f"{dt * 1e3:>10g}" for dt in s.dts)
    width = max(len(r.variant.label) for r in s.results)
    lines = [
        f"Convergence study: {results.title}",
        f"model {results.environment.model_path} (sha256 {results.environment.model_sha256[:12]}), "
        f"elbow {results.elbow}",
        "",
        f"  {'max end-effector error [m] at dt [ms] =':<{width}}{head}  observed  expected",
    ]
    for r in s.results:
        cells = "".join(
            f"{e:>10.2e}" if f else f"{'(' + format(e, '.1e') + ')':>10}"
            for e, f in zip(r.errors, r.fitted, strict=True)
        )
        lines.append(
            f"  {r.variant.label:<{width}}{cells}  {r.observed_order:>8.3f}  "
            f"{r.variant.expected_order:>8d}"
        )
    if s.engine == "mujoco":
        lines.append(
            "  (in parentheses: not fitted, at or below the round-off floor "
            f"{s.roundoff_floor_m:.3g} m, or a coarse step of the fourth-order fits only)"
        )
    else:
        lines += _warp_study_notes(results)
    lines += [
        "",
        textwrap.fill(s.explanation, width=96, initial_indent="  ", subsequent_indent="  "),
        "",
    ]
    lines += [*checks_table(results.checks), "", verdict_line(results.checks)]
    return "\n".join(lines)


def _warp_study_notes(results: StudyResults) -> list[str]:
    """A Warp study's engine, its float32 floors, where each error stops shrinking and the
    variants it could not run."""
    s = results.study

    def fill(text: str) -> str:
        return textwrap.fill(text, width=96, initial_indent="  ", subsequent_indent="  ")

    engine = {"engine_version": "?", "precision": "?", "device": "?", **(results.engine or {})}
    floors = ", ".join(f"{f:.2g}" for f in s.fit_floors_m)
    lines = [
        f"  engine: MuJoCo Warp ({engine['engine_version']}, {engine['precision']}, device "
        f"{engine['device']}), each integrator's runs one batched launch",
        fill(
            "(in parentheses: not fitted, at or below its run's float32 floor "
            f"{FLOAT32_FIT_MARGIN:g} sqrt(N) u X = {floors} m at the steps above, or a coarse "
            "step a fit does not need)"
        ),
    ]
    for r in s.results:
        if r.floor_from_dt is not None:
            k = s.dts.index(r.floor_from_dt)
            lines.append(
                f"  {r.variant.label}: at float32's floor from dt = {r.floor_from_dt * 1e3:g} ms"
                f" down (about {max(r.errors[k:]):.2g} m): left out of the fit"
            )
    for _, label in s.not_run:
        lines.append(f"  {label}: not run")
    if s.not_run:
        lines.append(fill(f"({s.not_run_reason})"))
    return lines


def _gap_row(label: str, gap: Gap, width: int) -> str:
    return (
        f"  {label:<{width}}  {gap.max:>10.3g}  {gap.p50:>10.3g}  {gap.p90:>10.3g}  "
        f"{gap.p99:>10.3g}  {gap.worst_joint}, state {gap.worst_state}"
    )


def crosscheck(r: Crosscheck) -> str:
    """The settings, the gap as loaded, each attribution step, where a rigid-body gap
    is, the closed form, the checks."""
    env = r.environment
    lines = [
        f"crosscheck of {r.model_path} ({r.model_format.upper()}, sha256 "
        f"{env.model_sha256[:12]}): joints {', '.join(r.joints)}",
    ]
    if r.against is not None:
        lines.append(
            f"  MuJoCo loads it; Pinocchio loads {r.against} ({r.against_format.upper()}, "
            f"sha256 {(r.against_sha256 or '')[:12]}); joints matched by name"
        )
    lines += [
        f"{r.n_states} random states, seed {r.seed}: q uniform over each joint's range (or "
        f"[-pi, pi]), |qd| <= {r.qd_max:g} rad/s, |qdd| <= {r.qdd_max:g} rad/s^2",
        f"gravity: MuJoCo {r.gravity_mujoco}, Pinocchio {r.gravity_pinocchio}",
        "",
    ]
    width = 26
    lines.append(
        f"  {'|tau_MuJoCo - tau_RNEA| [N*m]':<{width}}  {'max':>10}  {'p50':>10}  {'p90':>10}  "
        f"{'p99':>10}  worst"
    )
    lines.append(_gap_row("as loaded", r.plain, width))
    lines.append(
        "  then removed in turn (each row: the gap with it and all above it removed; "
        "'moves the gap' per state and joint):"
    )
    for s in r.steps:
        lines.append(_gap_row(f"- {s.done}", s.after, width))
        mark = "PART of the gap" if s.explains else "no part of the gap"
        lines.append(
            f"      {s.what}: {s.model_has}; {s.how}; moves the torques by up to "
            f"{s.torque:.3g} N*m, the gap by {s.moves_alone:.3g} N*m alone and "
            f"{s.moves_in_turn:.3g} N*m in turn; {mark}"
        )
    lines.append(_gap_row("remaining", r.remaining, width))
    if r.explained_by:
        lines.append(
            f"  with exactly {', '.join(r.explained_by)} removed (what --allow of them "
            f"judges): {r.explained_gap.max:.3g} N*m"
        )
    if r.differences:
        lines += ["", "where the libraries read the file differently (world frame, q = 0):"]
        lines += [f"  {d.line()}" for d in r.differences[:10]]
        if len(r.differences) > 10:
            lines.append(f"  ... and {len(r.differences) - 10} more (in the JSON)")
    if r.kinematics is not None:
        lines += ["", *_robots(r.kinematics)]
    lines.append("")
    cf = r.closed_form
    if cf.arm is None:
        lines.append(f"closed form with link inertias: not applied ({cf.reason})")
    else:
        a = cf.arm
        lines += [
            "closed form with link inertias (arm/link_inertia), parameters read from the model:",
            f"  l1 = {a.l1:.6g} m; m1 = {a.m1:.6g} kg, COM {_pair(a.a1)} m, I1 = {a.I1:.6g} "
            f"kg*m^2; m2 = {a.m2:.6g} kg, COM {_pair(a.a2)} m, I2 = {a.I2:.6g} kg*m^2; gravity "
            f"in the plane {_pair(a.gravity)} m/s^2",
            f"  vs RNEA {cf.vs_rnea:.3g} N*m; vs mj_inverse with constraints off (joint terms "
            f"added) {cf.vs_mujoco:.3g} N*m",
        ]
        if cf.declined:
            lines.append(f"  {cf.declined}")
    lines.append("")
    lines += checks_table(r.checks)
    for note in r.notes:
        lines.append(f"note: {note}")
    lines += list(r.cautions.lines)
    lines += ["", r.verdict()]
    found = finding(r) if not r.passed and r.against is not None else None
    if found is not None and found.edit:
        lines.append(f"to make them the same robot, edit {found.edit}")
    return "\n".join(lines)


def _robots(k: Kinematics) -> list[str]:
    """The two files' robots compared: the bounds and what lies above them, upstream first."""
    b = k.bounds
    lines = [
        f"the two robots compared ({k.compared} quantities, q = 0 and "
        f"{len(k.configurations) - 1} seeded configurations; reach {k.reach:.4g} m, "
        f"{k.depth} placements deep): bounds {b.length.value:.3g} m, {b.angle.value:.3g} rad, "
        f"mass {b.mass.value:.3g}, inertia {b.inertia.value:.3g}, limits {b.limit.value:.3g} "
        "(relative)"
    ]
    if not k.mismatches:
        nearest = f": nearest {k.closest.short()}" if k.closest else ""
        return [*lines, f"  all within their bounds{nearest}"]
    lines += [f"  {m.short()}" for m in k.mismatches[:10]]
    if len(k.mismatches) > 10:
        lines.append(f"  ... and {len(k.mismatches) - 10} more (in the JSON)")
    return lines


def _pair(xy: tuple[float, float]) -> str:
    return f"({xy[0]:.6g}, {xy[1]:.6g})"


def engines(r: SideBySide) -> str:
    """The engines, the checks, the error-vs-dt table and the float32 floor line."""
    c, w = r.engines
    sw = r.sweep
    lines = [
        f"MuJoCo C vs MuJoCo Warp: {r.title}",
        f"model {r.environment.model_path} (sha256 {r.environment.model_sha256[:12]}), "
        f"{r.integrator}, dt = {r.dt:g} s, elbow {r.elbow}",
        f"  C: mujoco {c.version}, {c.precision}, {c.device}; Warp: {w.version}, "
        f"{w.precision}, device {w.device}",
        "",
        *checks_table(r.checks),
        "",
        f"  max end-effector error from the path [m] ({r.integrator}, midpoint torques held):",
        f"  {'dt [ms]':>9}  {'MuJoCo C':>10}  {'Warp':>10}  {'C, f32 ctrl':>11}",
    ]
    for h, ec, ew, e32 in zip(sw.dts, sw.c, sw.warp, sw.c_float32_controls, strict=True):
        mark = "  <- dt" if abs(h - r.dt) <= 1e-12 * r.dt else ""
        lines.append(f"  {1e3 * h:>9g}  {ec:>10.3g}  {ew:>10.3g}  {e32:>11.3g}{mark}")
    floored = sw.floor_m is not None and sw.floor_dt is not None
    lines.append(
        f"  observed order: C {sw.observed_order_c:.3f}, Warp {sw.observed_order_warp:.3f}"
        f"{' (above its floor)' if floored else ''}, expected {sw.expected_order}"
    )
    if sw.floor_m is not None and sw.floor_dt is not None:
        lines.append(
            f"  float32 floor: about {sw.floor_m:.2g} m; Warp's error stops shrinking below "
            f"dt = {1e3 * sw.floor_dt:g} ms"
        )
    # What sets the floor only where there is one; else the attribution says there is none.
    said = (
        f"floor set by: {sw.attribution}"
        if floored
        else f"{sw.attribution[0].upper()}{sw.attribution[1:]}"
    )
    lines += [
        textwrap.fill(said, width=96, initial_indent="  ", subsequent_indent="  "),
        "",
        verdict_line(r.checks),
    ]  # fmt: skip
    return "\n".join(lines)
