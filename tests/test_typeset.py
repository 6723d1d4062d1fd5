"""render/typeset: the checks' plain-text notation typeset for a page, and one number
notation for the page and the terminal."""

from __future__ import annotations

import math
import re
from html.parser import HTMLParser

import pytest

from validate.render import html, typeset
from validate.render.typeset import number, over, pair, plain, plain_pair

M = "\u2212"  # the true minus sign
X = "&#8239;×&#8239;10"  # the × 10 of a power of ten, as number() writes it
NBSP = "\N{NO-BREAK SPACE}"


@pytest.mark.parametrize(
    ("plain_text", "typeset_html"),
    [
        ("1e-09 N*m", f"1{X}<sup>{M}9</sup> N·m"),
        (
            "17.01 kg*m^2 and 1.7e-12 rad/s^2",
            "17.01 kg·m² and 1.7&#8239;×&#8239;10<sup>−12</sup> rad/s²",
        ),
        ("vanishes as dt -> 0", "vanishes as dt → 0"),
        (
            "round trip: mj_forward -> mj_inverse",
            "round trip: <code>mj_forward</code> → <code>mj_inverse</code>",
        ),
        ("largest at tau1, t = 0.500 s", "largest at τ₁, t = 0.500 s"),
        ("at theta = (2.6, -0.8) rad", f"at θ = (2.6, {M}0.8) rad"),
        ("10 x 1000 operations x eps x the largest", "10 × 1000 operations × ε × the largest"),
        ("at x = 1.5 m", "at x = 1.5 m"),  # a coordinate, not a product
        (
            "keeps (0.0, 0.0, -9.81); copy (0.0, -9.8, 0.0)",
            f"keeps (0, 0, {M}9.81); copy (0, {M}9.8, 0)",
        ),
        ("joint damping [0.05, 0.05]", "joint damping (0.05, 0.05)"),
        ("a_{2v} is read as a_{2y}", "a<sub>2v</sub> is read as a<sub>2y</sub>"),
        ("10 N eps X", "10 N ε X"),
        ("sqrt(N) u X, u = 2^-24", "√N u X, u = 2⁻²⁴"),
        ("exp(sqrt(g / (l1 + l2)) T)", "exp(√(g / (l1 + l2)) T)"),
        ("M qacc + c + G - tau", f"M qacc + c + G {M} τ"),
        ("|qd| <= 2 rad/s, [-pi, pi]", f"|q̇| ≤ 2 rad/s, [{M}π, π]"),
        ("is ~1e-15 of it; 4e+06 steps", f"is ≈1{X}<sup>{M}15</sup> of it; 4{X}<sup>6</sup> steps"),
        ("use --integrator rk4", "use <code>--integrator rk4</code>"),
        (
            "[checks] tracking_tolerance >= 1e-06",
            f"<code>[checks] tracking_tolerance</code> ≥ 1{X}<sup>{M}6</sup>",
        ),
        ("sigma_min", "σ<sub>min</sub>"),
        ("L (dt/T)^4", "L (dt/T)⁴"),
        # Left as written: words, hyphens, file names, equation numbers.
        (
            "non-finite float32's (3.13), (3.19) twolink.xml",
            "non-finite float32&#39;s (3.13), (3.19) twolink.xml",
        ),
    ],
)
def test_plain_text_is_typeset(plain_text: str, typeset_html: str) -> None:
    assert str(typeset.typeset(plain_text)).replace(NBSP, " ") == typeset_html


def test_a_number_keeps_its_unit_and_a_symbol_its_relation_on_one_line() -> None:
    shown = str(typeset.typeset("dt <= 8.92e-07 s meets 1e-06 m; 125.5 N*m as dt -> 0; l1, m"))
    assert shown == (
        f"dt{NBSP}≤ 8.92{X}<sup>{M}7</sup>{NBSP}s meets 1{X}<sup>{M}6</sup>{NBSP}m; "
        f"125.5{NBSP}N·m as dt{NBSP}→ 0; l1, m"
    )


class _Text(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.parts: list[str] = []

    def handle_data(self, data: str) -> None:
        self.parts.append(data)


def visible(page: str) -> str:
    """The text a reader sees: no tags, no attributes, no MathML, no LaTeX source."""
    page = re.sub(
        r"<style.*?</style>|<math.*?</math>|<code class=\"latex\">.*?</code>", "", page, flags=re.S
    )
    parser = _Text()
    parser.feed(page)
    return "".join(parser.parts)


def test_typeset_text_is_escaped_markup() -> None:
    shown = typeset.typeset('<b onclick="x()"> & tau1 N*m')
    assert "<b" not in shown and shown == "&lt;b onclick=&#34;x()&#34;&gt; &amp; τ₁ N·m"


def test_the_run_page_has_no_terminal_notation(example3a_results) -> None:
    from datetime import UTC, datetime
    from pathlib import Path

    page = html.run_page(
        example3a_results, Path("p.html"), command="python -m validate example3a",
        date=datetime(2025, 1, 31, tzinfo=UTC), json_path=None,
    )  # fmt: skip
    text = visible(page).replace(NBSP, " ")
    assert "τ₁" in text and "dt → 0" in text and "N·m" in text  # the typeset forms are there
    for terminal in ("N*m", "kg*m^2", "->", "^2", " eps ", "tau1", "e-09", "e-1"):
        assert terminal not in text, terminal
    # No Python list or tuple repr ([0.05, 0.05], (0.0, 0.0, -9.81)), no ASCII minus.
    assert not re.search(r"\[-?\d[\d.]*, -?\d", text)
    assert not re.search(r"\(-?\d+\.0, |, -?\d+\.0\)", text)
    assert not re.search(r"(?<![\w-])-\d", text)


def test_page_and_terminal_share_one_number_notation() -> None:
    for x, page, term in [
        (4.5912e-7, f"4.59{X}<sup>{M}7</sup>", "4.59e-07"),
        (6432.1, "6430", "6430"),
        (0.284, "0.284", "0.284"),
        (16.0, "16", "16"),
        (-2500.4, f"{M}2500", "-2500"),
        (250000.0, "250000", "250000"),
        (1.2e7, f"1.2{X}<sup>7</sup>", "1.2e+07"),
    ]:
        assert number(x) == page and plain(x) == term, x
    assert plain(math.nan) == "nan" and plain(-math.inf) == "-inf"
    # A failing value beside its tolerance: one notation, either side.
    assert pair(0.00112, 1e-6) == (f"1.12{X}<sup>{M}3</sup>", f"1{X}<sup>{M}6</sup>")
    assert plain_pair(0.00112, 1e-6) == ("1.12e-03", "1e-06")
    assert plain_pair(0.5, 0.15) == ("0.5", "0.15")
    assert over(0.00112, 1e-6) == "×1120 the tolerance" and over(1e-7, 1e-6) == ""


def test_a_title_is_typeset_without_markup() -> None:
    """A page's <title> takes no tags: the same characters, powers as superscripts."""
    shown = typeset.typeset_plain("from (1.7, -0.6) m, theta2 <= 0, 1e-06 m & <b>")
    assert shown == f"from (1.7, {M}0.6) m, θ₂ ≤ 0, 1\u202f×\u202f10⁻⁶ m & <b>"  # jinja escapes it


def test_a_fail_banner_typesets_its_causes(example3a_results) -> None:
    import dataclasses
    from datetime import UTC, datetime
    from pathlib import Path

    r = example3a_results
    failing = dataclasses.replace(
        r.checks[0], passed=False, cause="the residual vanishes as dt -> 0", rerun="--dt 5e-07"
    )
    page = html.run_page(
        dataclasses.replace(r, checks=(failing, *r.checks[1:])), Path("p.html"),
        command="python -m validate example3a", date=datetime(2025, 1, 31, tzinfo=UTC),
        json_path=None,
    )  # fmt: skip
    banner = visible(page.split('id="verdict"', 1)[1].split("</section>", 1)[0])
    assert "the residual vanishes as dt\N{NO-BREAK SPACE}→ 0" in banner and "->" not in banner
