"""The arm in motion: the animation's frames are the run's simulated joint angles."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from validate.arm import kinematics
from validate.render import animation
from validate.results import Results


def _turns(svg: str, joint: str) -> tuple[list[float], list[float]]:
    """(percentages, angles [deg]) of one joint's keyframes, the closing 100 % included."""
    block = re.search(rf"@keyframes fig-motion-{joint}\{{(.*?)\}}\}}", svg)
    assert block is not None, joint
    frames = re.findall(r"([\d.]+)%\{transform:rotate\((-?[\d.]+)deg\)", block.group(1) + "}")
    return [float(p) for p, _ in frames], [float(a) for _, a in frames]


def _moved(results: Results) -> Results:
    """The run with simulated angles far from the commanded ones (0.1 and -0.2 rad off):
    an animation of the commanded motion, or of the wrong rows, cannot pass for it."""
    s = results.series
    return dataclasses.replace(
        results, series=dataclasses.replace(s, q_sim=s.q_sim + np.array([0.1, -0.2]))
    )


@pytest.mark.parametrize("moved", [False, True])
def test_first_and_last_keyframes_are_the_first_and_last_simulated_poses(
    example3a_results: Results, moved: bool
) -> None:
    results = _moved(example3a_results) if moved else example3a_results
    svg = animation.motion_figure(results).svg
    pct1, deg1 = _turns(svg, "j1")
    pct2, deg2 = _turns(svg, "j2")
    assert pct1 == pct2 and pct1[0] == 0.0 and pct1[-1] == 100.0
    assert np.all(np.diff(pct1) > 0)
    drawn = np.radians([[deg1[0], deg2[0]], [deg1[-2], deg2[-2]]])
    arm = results.identified.arm
    q = results.series.q_sim[[0, -1]]
    for got, want in zip(kinematics.forward(drawn, arm), kinematics.forward(q, arm), strict=True):
        # Angles are written to 0.001°: 1.7e-5 rad, under 1e-4 m at a reach of 2 m.
        assert np.abs(got - want).max() < 1e-4
    # Every keyframe is a simulated pose, at its time's share of the motion.
    s = results.series.decimated()
    rows = animation.frame_rows(s.t)
    assert len(pct1) == len(rows) + 1 <= animation.FRAMES + 1
    assert np.allclose(deg1[:-1], np.degrees(s.q_sim[rows, 0]), atol=1e-3)
    assert np.allclose(deg2[:-1], np.degrees(s.q_sim[rows, 1]), atol=1e-3)


def test_the_animation_is_labelled_scriptless_and_still_on_request(
    example3a_results: Results,
) -> None:
    fig = animation.motion_figure(example3a_results)
    assert "<script" not in fig.svg and "<title>" in fig.svg and 'aria-label="' in fig.svg
    still = re.search(r"@media \(prefers-reduced-motion: reduce\)\{(.*?)\}\}", fig.svg)
    assert still is not None
    for part in ("j1", "j2", "trace"):
        assert f"#fig-motion-{part}" in still.group(1)
    # Without motion, the last pose and the whole trace are what the elements show.
    _, deg1 = _turns(fig.svg, "j1")
    assert f'id="fig-motion-j1" style="transform:rotate({deg1[-1]:.3f}deg)"' in fig.svg
    assert 'style="stroke-dashoffset:0"' in fig.svg
    assert f"played {animation.playback_s(1.0) / 1.0:.3g} times slower" in fig.caption
