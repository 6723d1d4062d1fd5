"""The cross-check as plain text for the terminal: the gap, its attribution, the verdict."""

from __future__ import annotations

from validate.crosscheck import Crosscheck, Gap


def _gap_row(label: str, gap: Gap, width: int) -> str:
    return (
        f"  {label:<{width}}  {gap.max:>10.3g}  {gap.p50:>10.3g}  {gap.p90:>10.3g}  "
        f"{gap.p99:>10.3g}  {gap.worst_joint}, state {gap.worst_state}"
    )


def render(r: Crosscheck) -> str:
    """The settings, the gap as loaded, each attribution step, the closed form, the checks."""
    env = r.environment
    lines = [
        f"crosscheck of {r.model_path} ({r.model_format.upper()}, sha256 "
        f"{env.model_sha256[:12]}): joints {', '.join(r.joints)}",
        f"{r.n_states} random states, seed {r.seed}: q uniform over each joint's range (or "
        f"[-pi, pi]), |qd| <= {r.qd_max:g} rad/s, |qdd| <= {r.qdd_max:g} rad/s^2",
        f"gravity: MuJoCo {r.gravity_mujoco}, Pinocchio {r.gravity_pinocchio}",
        "",
    ]
    width = 24
    lines.append(
        f"  {'|tau_MuJoCo - tau_RNEA| [N*m]':<{width}}  {'max':>10}  {'p50':>10}  {'p90':>10}  "
        f"{'p99':>10}  worst"
    )
    lines.append(_gap_row("as loaded", r.plain, width))
    lines.append("  then switched off in turn (each row: the gap with it and all above it off):")
    for s in r.steps:
        lines.append(_gap_row(f"- {s.effect}", s.after, width))
        mark = "EXPLAINS part of the gap" if s.explains else "no part of the gap"
        lines.append(
            f"      {s.what}: {s.model_has}; {s.how}; moves the torques by up to "
            f"{s.torque:.3g} N*m; {mark}"
        )
    lines.append(_gap_row("remaining", r.remaining, width))
    lines.append("")
    cf = r.closed_form
    if cf.arm is None:
        lines.append(f"closed form with link inertias: not applied ({cf.reason})")
    else:
        a = cf.arm
        lines += [
            "closed form with link inertias (analytic_inertia), parameters read from the model:",
            f"  l1 = {a.l1:.6g} m; m1 = {a.m1:.6g} kg, COM {_pair(a.a1)} m, I1 = {a.I1:.6g} "
            f"kg*m^2; m2 = {a.m2:.6g} kg, COM {_pair(a.a2)} m, I2 = {a.I2:.6g} kg*m^2; gravity "
            f"in the plane {_pair(a.gravity)} m/s^2",
            f"  vs RNEA {cf.vs_rnea:.3g} N*m; vs mj_inverse with constraints off (joint terms "
            f"added) {cf.vs_mujoco:.3g} N*m",
        ]
    lines.append("")
    name_width = max(len(c.name) for c in r.checks)
    for c in r.checks:
        verdict = "PASS" if c.passed else "FAIL"
        lines.append(
            f"  {c.name:<{name_width}}  {c.value:>10.3g}  {c.tolerance:>10.3g}  {c.unit:<5} "
            f"{verdict}"
        )
        lines.append(f"  {'':<{name_width}}    {c.detail}")
    for note in r.notes:
        lines.append(f"note: {note}")
    lines += ["", r.verdict()]
    return "\n".join(lines)


def _pair(xy: tuple[float, float]) -> str:
    return f"({xy[0]:.6g}, {xy[1]:.6g})"
