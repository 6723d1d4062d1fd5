"""The arm in motion: an SVG animation of the run, drawn from its simulated joint angles.

No script: CSS keyframes inside the SVG. The arm is a chain of nested groups (link 1
turns by θ1 about the base, link 2 by θ2 about joint 2), so each keyframe holds the two
angles themselves, read from the engine's recorded qpos (Series.q_sim) at evenly spaced
instants; the tool's trace is the simulated end effector (Series.p_sim), drawn as it goes
by its dash offset. Motion keeps the run's timing, slowed down by a stated factor, then
pauses on the last pose and loops. With `prefers-reduced-motion` nothing moves: the last
pose is shown, with the whole trace.
"""

from __future__ import annotations

import numpy as np

from validate.arm import kinematics
from validate.arrays import FloatArray
from validate.render.figures import SvgFigure
from validate.render.svgdraw import esc, num, text
from validate.results import Results

FRAMES = 90  # keyframes at most, evenly spaced in time
PAUSE_S = 1.0  # on the last pose, before the loop starts again
_W, _H = 720.0, 300.0  # the figure [pt], as wide as the other figures
_BOX = (40.0, 24.0, 440.0, 252.0)  # where the arm moves: x, y, width, height [pt]
_LINK, _MASS = "#333333", "#0072B2"


def frame_rows(t: FloatArray, frames: int = FRAMES) -> list[int]:
    """Rows of `t` nearest to `frames` evenly spaced instants, first and last included."""
    when = np.linspace(t[0], t[-1], min(frames, len(t)))
    return sorted({int(np.argmin(np.abs(t - w))) for w in when} | {0, len(t) - 1})


def playback_s(duration_s: float) -> float:
    """How long the motion plays on the page [s]: four times the run, within 3 to 12 s."""
    return float(np.clip(4.0 * duration_s, 3.0, 12.0))


def motion_figure(results: Results) -> SvgFigure:
    fig_id = "fig-motion"
    s = results.series.decimated()  # the rows of the JSON
    arm = results.identified.arm
    rows = frame_rows(s.t)
    t, q, tip = s.t[rows], s.q_sim[rows], s.p_sim[rows]
    span = float(t[-1] - t[0])
    play = playback_s(span)
    # Page coordinates, y up, one scale on both axes: every pose, base included, fills the box.
    elbow, _ = kinematics.forward(q, arm)
    seen = np.concatenate([np.zeros((1, 2)), elbow, tip, s.p_cmd])
    lo, hi = seen.min(axis=0), seen.max(axis=0)
    x0, y0, bw, bh = _BOX
    scale = min(bw / max(hi[0] - lo[0], 1e-9), bh / max(hi[1] - lo[1], 1e-9))
    mid = (lo + hi) / 2

    def page(p: FloatArray) -> FloatArray:
        return np.column_stack(
            [x0 + bw / 2 + scale * (p[:, 0] - mid[0]), y0 + bh / 2 - scale * (p[:, 1] - mid[1])]
        )

    bx, by = (float(v) for v in page(np.zeros((1, 2)))[0])

    trace = page(tip)
    steps = np.linalg.norm(np.diff(trace, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    length = max(float(along[-1]), 1e-9)
    moving = play / (play + PAUSE_S)  # the share of the loop in motion
    pct = [100.0 * moving * float(tk - t[0]) / max(span, 1e-300) for tk in t]
    deg = np.degrees(q)

    def keyframes(name: str, values: list[str], last: str) -> str:
        steps = "".join(f"{num(p)}%{{{v}}}" for p, v in zip(pct, values, strict=True))
        return f"@keyframes {fig_id}-{name}{{{steps}100%{{{last}}}}}"

    turn1 = [f"transform:rotate({a:.3f}deg)" for a in deg[:, 0]]
    turn2 = [f"transform:rotate({a:.3f}deg)" for a in deg[:, 1]]
    drawn = [f"stroke-dashoffset:{length - a:.2f}" for a in along]
    loop = f"{num(play + PAUSE_S)}s linear infinite"
    css = (
        keyframes("j1", turn1, turn1[-1])
        + keyframes("j2", turn2, turn2[-1])
        + keyframes("trace", drawn, drawn[-1])
        + f"#{fig_id}-j1{{animation:{fig_id}-j1 {loop}}}"
        + f"#{fig_id}-j2{{animation:{fig_id}-j2 {loop}}}"
        + f"#{fig_id}-trace{{animation:{fig_id}-trace {loop}}}"
        + "@media (prefers-reduced-motion: reduce){"
        + f"#{fig_id}-j1,#{fig_id}-j2,#{fig_id}-trace{{animation:none}}}}"
    )
    commanded = page(s.p_cmd[[0, -1]]) if _straight(s.p_cmd) else page(s.p_cmd[frame_rows(s.t)])
    l1, l2 = scale * arm.l1, scale * arm.l2
    factor = play / max(span, 1e-300)
    title = "The arm in motion"
    label = (
        f"Animation of the arm along its path: {span:.2f} s of simulated motion from the "
        f"run's joint angles, played {factor:.3g} times slower, looped"
    )
    svg = (
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" aria-label="{esc(label)}" '
        f'width="{num(_W)}pt" height="{num(_H)}pt" viewBox="0 0 {num(_W)} {num(_H)}" '
        "font-family=\"'DejaVu Sans', Verdana, Arial, Helvetica, sans-serif\">\n"
        f"<title>{esc(label)}</title>\n<style>{css}</style>\n"
        f'<path d="{_poly(commanded)}" fill="none" stroke="#bbbbbb" stroke-width="7"/>\n'
        f'<path id="{fig_id}-trace" d="{_poly(trace)}" fill="none" stroke="#000000" '
        f'stroke-width="1.4" stroke-dasharray="{length:.2f} {length + 1:.2f}" '
        'style="stroke-dashoffset:0"/>\n'
        f'<g transform="translate({num(bx)} {num(by)}) scale(1 -1)">'
        f'<g id="{fig_id}-j1" style="{turn1[-1]}">'
        f'<path d="M0 0H{num(l1)}" stroke="{_LINK}" stroke-width="5" stroke-linecap="round"/>'
        f'<g transform="translate({num(l1)} 0)"><g id="{fig_id}-j2" style="{turn2[-1]}">'
        f'<path d="M0 0H{num(l2)}" stroke="{_LINK}" stroke-width="5" stroke-linecap="round"/>'
        f'<circle cx="{num(l2)}" cy="0" r="6" fill="{_MASS}" stroke="#ffffff"/>'
        f'</g><circle r="6" fill="{_MASS}" stroke="#ffffff"/></g></g>'
        '<rect x="-6" y="-6" width="12" height="12" fill="#222222"/></g>\n'
        + _key(x0 + bw + 30.0, y0 + 30.0, span, factor)
        + "</svg>\n"
    )
    caption = (
        f"The run replayed: the arm at {len(rows)} instants evenly spaced over its "
        f"{span:.2f} s, each pose drawn from the simulated joint angles (MuJoCo's recorded "
        f"qpos, the JSON's series.q_sim) with the identified l1 = {arm.l1:.4g} m and "
        f"l2 = {arm.l2:.4g} m, played {factor:.3g} times slower than simulated time, then "
        f"held {PAUSE_S:g} s and looped. The black trace is the simulated end effector; it "
        "should lie on the commanded straight line (grey band) all the way. With reduced "
        "motion requested, the last pose is shown, with the whole trace."
    )
    return SvgFigure(id=fig_id, title=title, caption=caption, svg=svg)


def _straight(p: FloatArray) -> bool:
    """Whether the commanded path is one straight segment (then two points draw it)."""
    ends = p[-1] - p[0]
    normal = np.array([-ends[1], ends[0]]) / max(float(np.linalg.norm(ends)), 1e-300)
    return bool(np.abs((p - p[0]) @ normal).max() <= 1e-9 * max(1.0, float(np.abs(p).max())))


def _poly(points: FloatArray) -> str:
    return "M" + "L".join(f"{num(x)} {num(y)}" for x, y in np.round(points, 2).tolist())


def _key(x: float, y: float, span: float, factor: float) -> str:
    """The legend: what each mark is, and the pace."""
    rows = [
        ('<rect x="{x}" y="{y}" width="10" height="10" fill="#222222"/>', "joint 1 (base)"),
        (
            '<circle cx="{cx}" cy="{cy}" r="6" fill="' + _MASS + '"/>',
            "m1 at joint 2, m2 at the tip",
        ),
        ('<path d="M{x} {cy}h22" stroke="#bbbbbb" stroke-width="7"/>', "commanded path"),
        ('<path d="M{x} {cy}h22" stroke="#000000" stroke-width="1.4"/>', "simulated end effector"),
    ]
    out = []
    for k, (mark, words) in enumerate(rows):
        yy = y + 22.0 * k
        out.append(
            mark.format(x=num(x), y=num(yy - 5), cx=num(x + 5), cy=num(yy))
            + text(x + 30, yy, words, size=10, va="center")
        )
    pace = f"{span:.2f} s of motion, shown\n{factor:.3g}× slower, then a {PAUSE_S:g} s pause"
    out.append(text(x, y + 22.0 * len(rows) + 14, pace, size=10, color="#444444", va="center"))
    return "<g>" + "".join(out) + "</g>\n"
