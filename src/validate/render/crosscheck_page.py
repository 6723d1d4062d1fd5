"""The cross-check's HTML page: verdict, the gap, its attribution, the closed form, checks.

One self-contained page (inline SVG, inline style, no script) that reads only the
:class:`validate.crosscheck.Crosscheck`; no physics is computed here. It carries the
report's generator marker, so `validate.outputs.refuse_foreign_page` protects it like a run's.
"""

from __future__ import annotations

import html
import math
from pathlib import Path

from validate.crosscheck import Crosscheck, Gap
from validate.outputs import PAGE_MARKER
from validate.render.figures import SvgFigure, new_figure, style, svg_figure

_STYLE = (
    "body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;"
    "color:#222}table{border-collapse:collapse;margin:.5rem 0 1.2rem}td,th{border-bottom:"
    "1px solid #ddd;padding:.25rem .6rem;text-align:left;vertical-align:top}"
    ".pass{color:#17692a;font-weight:bold}.fail{color:#a11;font-weight:"
    "bold}.note{color:#555}figure{margin:1rem 0}svg{max-width:100%;height:auto}"
)


def _e(x: object) -> str:
    return html.escape(str(x))


def _n(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.3g}"


def _xy(pair: tuple[float, float]) -> str:
    return f"({pair[0]:.6g}, {pair[1]:.6g})"


def gap_figure(r: Crosscheck) -> SvgFigure:
    """The largest gap as loaded and after each attribution step, on a log axis."""
    labels = ["as loaded", *(s.effect for s in r.steps)]
    values = [r.plain.max, *(s.after.max for s in r.steps)]
    floor = min(v for v in [*values, r.bound] if v > 0) / 10 if any(values) else 1e-17
    with style("fig-gap"):
        fig = new_figure(7.0, 3.0, left=0.9, bottom=0.9)
        ax = fig.add_subplot()
        ax.bar(range(len(values)), [max(v, floor) for v in values], color="#3a6ea5")
        ax.axhline(r.bound, color="#a11", linestyle="--", label=f"bound {r.bound:.3g} N·m")
        ax.set_yscale("log")
        ax.set_xticks(range(len(values)), labels, rotation=20)
        ax.set_ylabel("max |τ_MuJoCo − τ_RNEA| [N·m]")
        ax.set_title("The gap as each effect is switched off in turn")
        ax.legend(loc="upper right")
        return svg_figure(
            "fig-gap",
            fig,
            title="Attribution",
            caption="Each bar is the largest gap over the states with that effect and all "
            "to its left switched off; an effect explains the part of the gap its step "
            "removes. The last bar must fall below the dashed bound.",
        )


def _gap_row(label: str, g: Gap) -> str:
    return (
        f"<tr><td>{_e(label)}</td><td>{_n(g.max)}</td><td>{_n(g.p50)}</td><td>{_n(g.p90)}"
        f"</td><td>{_n(g.p99)}</td><td>{_e(g.worst_joint)}, state {g.worst_state}</td></tr>"
    )


def render(r: Crosscheck, *, json_href: str | None) -> str:
    """The page as one HTML string."""
    verdict = r.verdict()
    klass = "pass" if r.passed else "fail"
    figure = gap_figure(r)
    head = "<tr><th></th><th>max</th><th>p50</th><th>p90</th><th>p99</th><th>worst</th></tr>"
    steps = "".join(
        f"<tr><td>{_e(s.effect)}</td><td>{_e(s.what)}</td><td>{_e(s.model_has)}</td>"
        f"<td>{_e(s.how)}</td><td>{_n(s.torque)}</td><td>{_n(s.after.max)}</td>"
        f"<td>{'yes' if s.explains else 'no'}</td></tr>"
        for s in r.steps
    )
    checks = "".join(
        f"<tr><td>{_e(c.name)}</td><td>{_n(c.value)}</td><td>{_n(c.tolerance)}</td>"
        f"<td>{_e(c.unit)}</td><td class='{'pass' if c.passed else 'fail'}'>"
        f"{'PASS' if c.passed else 'FAIL'}</td><td>{_e(c.detail)}; {_e(c.reason)}</td></tr>"
        for c in r.checks
    )
    cf = r.closed_form
    if cf.arm is None:
        closed = f"<p>Not applied: {_e(cf.reason)}.</p>"
    else:
        a = cf.arm
        closed = (
            f"<p>{_e(cf.reason)}: l1 = {a.l1:.6g} m; m1 = {a.m1:.6g} kg, COM {_xy(a.a1)} m, "
            f"I1 = {a.I1:.6g} kg·m²; m2 = {a.m2:.6g} kg, COM {_xy(a.a2)} m, I2 = {a.I2:.6g} "
            f"kg·m²; gravity in the plane {_xy(a.gravity)} m/s².</p><p>Against RNEA "
            f"{_n(cf.vs_rnea)} N·m; "
            f"against mj_inverse with contacts and constraints off {_n(cf.vs_mujoco)} N·m.</p>"
        )
    env = r.environment
    notes = "".join(f"<li class='note'>{_e(n)}</li>" for n in r.notes)
    link = f"<p><a href='{_e(json_href)}'>JSON results</a></p>" if json_href else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
{PAGE_MARKER}
<title>crosscheck: {_e(Path(r.model_path).name)}</title><style>{_STYLE}</style></head>
<body>
<h1>Cross-check of {_e(Path(r.model_path).name)}</h1>
<p class="{klass}">{_e(verdict)}</p>
<p>{_e(r.model_format.upper())} file {_e(r.model_path)} (sha256 {_e(env.model_sha256)});
joints {_e(", ".join(r.joints))}. {r.n_states} random states, seed {r.seed}: q uniform over
each joint's range (or [−π, π]), |q̇| ≤ {r.qd_max:g} rad/s, |q̈| ≤ {r.qdd_max:g} rad/s².
Gravity: MuJoCo {_e(r.gravity_mujoco)}, Pinocchio {_e(r.gravity_pinocchio)}.</p>
<h2>The gap</h2>
<table>{head}{_gap_row("as loaded", r.plain)}{_gap_row("remaining", r.remaining)}</table>
<figure id="{figure.id}">{figure.svg}<figcaption>{_e(figure.caption)}</figcaption></figure>
<h2>Attribution</h2>
<table><tr><th>effect</th><th>what</th><th>the model has</th><th>switched off by</th>
<th>moves τ by [N·m]</th><th>gap after [N·m]</th><th>explains</th></tr>{steps}</table>
<h2>Closed form with link inertias</h2>{closed}
<h2>Checks</h2>
<table><tr><th>check</th><th>value</th><th>tolerance</th><th>unit</th><th>verdict</th>
<th>detail; reason for the tolerance</th></tr>{checks}</table>
<ul>{notes}</ul>
{link}
<p class="note">validate {_e(env.validate)}, Python {_e(env.python)}, numpy {_e(env.numpy)},
MuJoCo {_e(env.mujoco)}, Pinocchio {_e(env.pinocchio)}, {_e(env.platform)}</p>
</body></html>
"""
