"""The HTML report: parsed back, it must say what the JSON says.

The page is read with the standard library's html.parser into a small tree; every
number on it is compared with the JSON written beside it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from datetime import UTC, datetime
from html.parser import HTMLParser
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import assert_close

from validate import crosscheck, outputs, provenance
from validate.__main__ import main
from validate.arm.printed_equations import EQUATIONS
from validate.crosscheck import Crosscheck, erd
from validate.errors import ValidateError
from validate.render import crosscheck_page, figures, html, mathml
from validate.render import run_figures as plots
from validate.render.table import TABLE_COLUMNS
from validate.render.typeset import typeset
from validate.task import scenario

FIGURE_IDS = (
    "fig-path", "fig-tracking", "fig-joints", "fig-torques", "fig-parts", "fig-convergence",
    "fig-energy",
)  # fmt: skip
DATE = datetime(2025, 1, 31, 14, 5, 9, tzinfo=UTC)
PAGE_LIMIT_BYTES = 2_000_000
VOID = {"meta", "link", "br", "hr", "img", "input", "source", "wbr"}


@dataclasses.dataclass
class Node:
    tag: str
    attrs: dict[str, str]
    children: list[Any] = dataclasses.field(default_factory=list)

    def text(self) -> str:
        return "".join(c if isinstance(c, str) else c.text() for c in self.children)

    def iter(self):
        yield self
        for c in self.children:
            if isinstance(c, Node):
                yield from c.iter()

    def find_all(self, tag: str, **attrs: str) -> list[Node]:
        return [n for n in self.iter() if n.tag == tag and all(
            n.attrs.get(k.replace("_", "-")) == v for k, v in attrs.items())]  # fmt: skip

    def by_id(self, element_id: str) -> Node:
        found = [n for n in self.iter() if n.attrs.get("id") == element_id]
        assert len(found) == 1, f"{len(found)} elements with id {element_id!r}"
        return found[0]

    def classes(self) -> set[str]:
        return set(self.attrs.get("class", "").split())


class TreeBuilder(HTMLParser):
    """A strict tree: every element must be closed by its own end tag."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.root = Node("#document", {})
        self.stack = [self.root]

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        node = Node(tag, {k: v or "" for k, v in attrs})
        self.stack[-1].children.append(node)
        if tag not in VOID:
            self.stack.append(node)

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.stack[-1].children.append(Node(tag, {k: v or "" for k, v in attrs}))

    def handle_endtag(self, tag: str) -> None:
        assert self.stack[-1].tag == tag, f"</{tag}> closes <{self.stack[-1].tag}>"
        self.stack.pop()

    def handle_data(self, data: str) -> None:
        self.stack[-1].children.append(data)


def parse(text: str) -> Node:
    builder = TreeBuilder()
    builder.feed(text)
    builder.close()
    assert builder.stack == [builder.root], f"unclosed: {[n.tag for n in builder.stack]}"
    return builder.root


def shown(plain: str) -> str:
    """How the page shows a check's plain text (typeset.typeset), as its visible text."""
    return parse(str(typeset(plain))).text()


def shown_number(text: str) -> float:
    """'4.59 × 10−7', '−41.410' or '0' as a float."""
    text = " ".join(text.split()).replace("\u2212", "-").replace("\u202f", "")
    if "×10" in text.replace(" ", ""):
        mantissa, power = text.replace(" ", "").split("×10")
        return float(mantissa) * 10.0 ** int(power)
    return float(text)


def write_page(results, folder: Path) -> tuple[Path, dict[str, Any]]:
    json_path = folder / "example3a.json"
    outputs.write_atomic(json_path, results.to_json())
    page = outputs.page_path(json_path)
    text = html.run_page(results, page, command="python -m validate example3a", date=DATE,
                         json_path=json_path)  # fmt: skip
    outputs.write_atomic(page, text)
    return page, json.loads(json_path.read_text("utf-8"))


@pytest.fixture(scope="module")
def written(example3a_results, tmp_path_factory) -> tuple[Path, dict[str, Any], Node]:
    page, doc = write_page(example3a_results, tmp_path_factory.mktemp("report"))
    return page, doc, parse(page.read_text("utf-8"))


def test_banner_says_pass_first(written) -> None:
    _, doc, tree = written
    banner = tree.by_id("verdict")
    assert doc["passed"] is True
    assert "pass" in banner.classes()
    assert tree.by_id("verdict-word").text().strip() == "PASS"
    assert f"All {len(doc['checks'])} checks passed" in banner.text()
    # The verdict comes before any other section.
    sections = [n.attrs["id"] for n in tree.find_all("section")]
    assert sections[0] == "verdict"
    assert tree.find_all("title")[0].text().startswith("PASS")


def test_every_check_has_a_row_that_agrees_with_the_json(written) -> None:
    _, doc, tree = written
    rows = tree.by_id("checks").find_all("tr")[1:]  # after the header row
    assert len(rows) == len(doc["checks"]) > 0
    for row, check in zip(rows, doc["checks"], strict=True):
        name = check["name"]
        assert row.attrs["data-name"] == name
        assert ("pass" if check["passed"] else "fail") in row.classes()
        cells = {c.attrs["class"].split()[-1]: c for c in row.find_all("td")}
        for key in ("name", "meaning", "detail", "reason"):
            assert shown(check[key]) in cells["name"].text(), (name, key)
        assert cells["verdict"].text().strip() == ("PASS" if check["passed"] else "FAIL")
        assert cells["unit"].text().strip() == html.unit(check["unit"])
        for key in ("value", "tolerance"):
            # The attribute holds the exact number; the text rounds it to 3 digits.
            assert float(cells[key].attrs["data-value"]) == check[key], (name, key)
            assert_close(shown_number(cells[key].text()), check[key], atol=0, rtol=5e-3,
                         msg=f"{name}: shown {key}")  # fmt: skip


def test_every_figure_is_inline_svg_with_its_stable_id(written) -> None:
    page, _, tree = written
    for fig_id in FIGURE_IDS:
        fig = tree.by_id(fig_id)
        assert fig.tag == "figure"
        svgs = fig.find_all("svg")
        assert len(svgs) == 1, fig_id
        assert len(svgs[0].find_all("path")) > 10, f"{fig_id} draws nothing"
        assert fig.find_all("figcaption")[0].text().strip()
    ids = [n.attrs["id"] for n in tree.iter() if "id" in n.attrs]
    assert len(ids) == len(set(ids)), "ids inside the inline SVGs must not collide"
    assert page.stat().st_size < PAGE_LIMIT_BYTES


def test_book_table_agrees_with_the_json_in_degrees(written) -> None:
    _, doc, tree = written
    rows = tree.by_id("book-table").find_all("tbody")[0].find_all("tr")
    assert len(rows) == len(doc["table"]) == 12
    by_key = {c.key: c for c in TABLE_COLUMNS}
    for row, expected in zip(rows, doc["table"], strict=True):
        assert row.attrs["data-side"] == (expected["side"] or "")
        for cell in row.find_all("td"):
            key = cell.attrs["data-key"]
            assert float(cell.attrs["data-value"]) == expected[key], key
            col = by_key[key]
            number = cell.children[0].strip()  # before the "before/after switch" note
            half_digit = 0.51 * 10.0**-col.decimals  # the text is rounded to col.decimals
            assert_close(shown_number(number), expected[key] * col.scale, rtol=0,
                         atol=half_digit, msg=f"t = {expected['t']}: {key}")  # fmt: skip
    degrees = [c for c in TABLE_COLUMNS if c.key.startswith(("theta", "omega", "alpha"))]
    assert all(c.unit.startswith("deg") and c.scale == 180 / math.pi for c in degrees)
    sides = [r.find_all("td")[0].text() for r in rows if r.attrs["data-side"]]
    assert ["before switch" in sides[0], "after switch" in sides[1]] == [True, True]


def test_provenance_names_command_model_versions_and_links_the_json(written) -> None:
    page, doc, tree = written
    text = " ".join(tree.by_id("provenance").text().split())
    env = doc["environment"]
    for value in ("python -m validate example3a", "2025-01-31 14:05:09 UTC", env["model_path"],
                  env["model_sha256"], env["numpy"], env["mujoco"], env["pinocchio"],
                  env["python"], env["validate"]):  # fmt: skip
        assert value in text, value
    # What the page used: its figures are validate's own SVG, so no matplotlib.
    used = tree.by_id("libraries").text()
    assert f"latex2mathml {version('latex2mathml')}" in used and "pinocchio" in used
    assert "matplotlib" not in text and "render/svgplot" in text
    link = tree.by_id("json-link")
    target = (page.parent / link.attrs["href"]).resolve()
    assert target == (page.parent / "example3a.json").resolve() and target.is_file()


def test_identified_arm_table_agrees_with_the_json(written) -> None:
    _, doc, tree = written
    found = doc["identified_arm"]
    section = tree.by_id("arm")
    rows = section.find_all("tr")[1:]  # after the header row
    assert [(r.attrs["data-body"], r.attrs["data-counts-as"]) for r in rows] == [
        (b["body"], b["counts_as"]) for b in found["masses"]
    ]
    assert [b["counts_as"] for b in found["masses"]] == ["m1", "m2"]
    for row, body in zip(rows, found["masses"], strict=True):
        values = [
            float(c.attrs["data-value"]) for c in row.find_all("td") if "data-value" in c.attrs
        ]
        assert values == [body["mass"], body["offset"], body["inertia"]]
        assert f"link {body['joint']}" in row.text()
    text = " ".join(section.text().split())
    arm = found["arm"]
    assert f"m1 = {arm['m1']:g} kg, m2 = {arm['m2']:g} kg, g = {arm['g']:g} m/s²" in text


def test_the_run_page_is_drawn_without_matplotlib() -> None:
    """Its provenance lists no matplotlib because drawing it imports none."""
    code = (
        "import sys; from datetime import UTC, datetime; from pathlib import Path; "
        "from validate import pipeline; from validate.render import html; "
        "from validate.task import scenario; "
        "r = pipeline.run(scenario.load_named('example3a'), "
        "model_path=Path('models/twolink.xml')); "
        "html.run_page(r, Path('p.html'), command='c', date=datetime.now(UTC), json_path=None); "
        "print('matplotlib' in sys.modules)"
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_page_is_self_contained(written) -> None:
    page, _, tree = written
    text = page.read_text("utf-8")
    assert outputs.PAGE_MARKER in text
    assert "<script" not in text and "@import" not in text
    assert tree.find_all("link") == [] and tree.find_all("img") == []
    for node in tree.iter():
        for attr in ("src", "href", "xlink:href"):
            value = node.attrs.get(attr, "")
            assert not value.startswith(("http:", "https:", "//")), (node.tag, value)
    assert "url(http" not in text


def test_a_failing_run_writes_its_page_marked_fail_with_file_strings_escaped(
    mutant, tmp_path, capsys
) -> None:
    model = mutant(('mass="4.535"', 'mass="4.58035"'), name='m2<script>alert("x").xml')
    out = tmp_path / "out"
    assert main(["example3a", "--model", str(model), "--out", str(out)]) == 1
    assert f"wrote {out / 'example3a.html'}" in capsys.readouterr().out
    doc = json.loads((out / "example3a.json").read_text("utf-8"))
    text = (out / "example3a.html").read_text("utf-8")
    tree = parse(text)
    assert "fail" in tree.by_id("verdict").classes()
    assert tree.by_id("verdict-word").text().strip() == "FAIL"
    failing = [c["name"] for c in doc["checks"] if not c["passed"]]
    assert "model audit: arm parameters" in failing
    rows = {r.attrs["data-name"]: r for r in tree.find_all("tr") if "data-name" in r.attrs}
    links = {a.text(): a.attrs["href"] for a in tree.by_id("verdict").find_all("a")}
    for name in failing:
        assert "fail" in rows[name].classes()
        assert links[shown(name)] == f"#{rows[name].attrs['id']}"  # the banner links to the row
    # The model's file name reaches the page as text, never as markup.
    assert "<script" not in text
    assert "m2&lt;script&gt;alert(&#34;x&#34;).xml" in text
    assert str(model) in tree.by_id("provenance").text()


def test_strings_from_scenario_and_checks_are_escaped(example3a_results) -> None:
    r = example3a_results
    evil = '<b onclick="x()">bold</b> & <i>'
    check = dataclasses.replace(r.checks[0], detail=evil, meaning=evil, name=evil)
    results = dataclasses.replace(
        r,
        settings=dataclasses.replace(r.settings, title=evil, scenario=evil),
        checks=(check, *r.checks[1:]),
        warnings=(evil,),
    )
    text = html.run_page(
        results, Path("page.html"), command=f"python -m validate {evil}", date=DATE, json_path=None
    )
    assert "<b onclick" not in text and "<i>" not in text
    assert "&lt;b onclick=&#34;x()&#34;&gt;bold&lt;/b&gt; &amp; &lt;i&gt;" in text
    tree = parse(text)
    assert tree.find_all("b") == [] and tree.find_all("i") == []
    assert tree.find_all("tr", data_name=evil)
    assert evil in tree.by_id("warnings").text()  # a warning is shown, as text


def test_captions_speak_of_a_switch_only_when_there_is_one(example3a_results) -> None:
    r = example3a_results
    assert r.settings.switch_times == (0.5,)
    assert "switch" in plots.tracking_figure(r).caption
    smooth = dataclasses.replace(r, settings=dataclasses.replace(r.settings, switch_times=()))
    for make in plots.FIGURES:
        assert "switch" not in make(smooth).caption, make.__name__


def test_write_is_atomic(written, example3a_results, tmp_path, monkeypatch) -> None:
    old_page, *_ = written
    assert sorted(p.name for p in old_page.parent.iterdir()) == ["example3a.html",
                                                                 "example3a.json"]  # fmt: skip
    page = tmp_path / "example3a.html"
    first = old_page.read_text("utf-8")
    page.write_text(first, "utf-8")

    # A failure while drawing leaves the old page as it was.
    def broken(results):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(plots, "FIGURES", (broken, *plots.FIGURES))
    with pytest.raises(RuntimeError, match="figure failed"):
        outputs.write_atomic(
            page, html.run_page(example3a_results, page, command="x", date=DATE, json_path=None)
        )
    monkeypatch.undo()
    # So does a failure at the rename, and no temporary file is left behind.
    monkeypatch.setattr(outputs.os, "replace", _raise_oserror)
    with pytest.raises(OSError, match="disk full"):
        outputs.write_atomic(
            page, html.run_page(example3a_results, page, command="y", date=DATE, json_path=None)
        )
    assert page.read_text("utf-8") == first
    assert [p.name for p in tmp_path.iterdir()] == ["example3a.html"]


def _raise_oserror(*args: Any) -> None:
    raise OSError("disk full")


def test_cli_no_report_and_foreign_page(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["example3a", "--out", str(out), "--no-report"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["example3a.json"]
    # A file of the user's where the page would go is never overwritten.
    foreign = tmp_path / "other" / "example3a.html"
    foreign.parent.mkdir()
    foreign.write_text("<p>my notes</p>")
    assert main(["example3a", "--out", str(foreign.parent)]) == 2
    assert "not a validate report" in capsys.readouterr().err
    assert foreign.read_text() == "<p>my notes</p>"
    assert not (foreign.parent / "example3a.json").exists()
    with pytest.raises(ValidateError, match=r"ends in \.html"):
        outputs.page_path(tmp_path / "results.html")


def test_numbers_for_people() -> None:
    assert html.number(4.5912e-7) == "4.59&#8239;×&#8239;10<sup>\u22127</sup>"
    assert html.number(1e-9) == "1&#8239;×&#8239;10<sup>\u22129</sup>"
    assert html.number(0.0) == "0" and html.number(16.0) == "16"
    assert html.number(0.284) == "0.284"
    # Past 3 integer digits, rounded to 3 significant ones, not "g"'s 6.43e+03.
    assert html.number(6432.1) == "6430" and html.number(-2500.4) == "\u22122500"
    assert html.number(math.nan) == "not finite" and html.number(math.inf) == "infinite"
    assert html.fixed(-0.0004, 3) == "0.000" and html.fixed(-41.41, 2) == "\u221241.41"
    assert figures.sci(4.5912e-7) == "4.59 × 10⁻⁷" and figures.sci(1e-6) == "1 × 10⁻⁶"
    assert figures.power_of_ten(1e-12) == "10⁻¹²"


def test_plot_indices_keep_the_peak_and_bound_the_size() -> None:
    n = 100_001  # dt = 1e-5 s over 1 s
    t = np.linspace(0.0, 1.0, n)
    y = np.sin(40 * t) * 1e-7
    y[73_219] = 5e-6  # a one-sample spike must survive
    keep = figures.plot_indices(y)
    assert len(keep) <= figures.MAX_POINTS
    assert {0, n - 1, 73_219} <= set(keep.tolist())
    assert y[keep].max() == y.max() and y[keep].min() == y.min()
    assert figures.plot_indices(y[:500]).tolist() == list(range(500))


def test_figures_are_deterministic(example3a_results) -> None:
    a = plots.tracking_figure(example3a_results)
    b = plots.tracking_figure(example3a_results)
    assert a.svg == b.svg
    assert 'id="fig-tracking-' in a.svg and "<?xml" not in a.svg


def test_git_commit_only_for_the_harness_clone(tmp_path, monkeypatch) -> None:
    clone = tmp_path / "clone"
    package = clone / "src" / "validate"
    package.mkdir(parents=True)
    assert provenance.git_commit(package) is None  # not a clone
    (package / "__init__.py").write_text("")

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=clone, check=True, capture_output=True,
                              text=True).stdout.strip()  # fmt: skip

    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "x")
    head = git("rev-parse", "HEAD")
    assert provenance.git_commit(package.resolve()) == head
    (package / "__init__.py").write_text("x = 1\n")
    assert provenance.git_commit(package.resolve()) == f"{head} + local changes"
    # A package that is not the clone's src/validate gets no commit from that clone.
    other = clone / "lib"
    other.mkdir()
    assert provenance.git_commit(other.resolve()) is None
    monkeypatch.setenv("PATH", "")
    assert provenance.git_commit(package.resolve()) is None  # no git at all


# --- The printed equations, typeset. ---


def test_every_printed_equation_is_typeset_as_mathml_with_its_source(written) -> None:
    _, doc, tree = written
    rows = tree.by_id("depth").find_all("table", **{"class": "equations"})[0].find_all("tr")[1:]
    assert [r.attrs["data-id"] for r in rows] == [e["id"] for e in doc["equations"]]
    assert len(rows) == 11 and sum(e["corrected"] is not None for e in doc["equations"]) == 3
    for row, e in zip(rows, doc["equations"], strict=True):
        sources = [e["printed"]] + ([e["corrected"]] if e["corrected"] else [])
        boxes = [n for n in row.iter() if "math" in n.classes()]
        assert len(boxes) == len(sources), e["id"]
        for box, latex in zip(boxes, sources, strict=True):
            # Typeset, not the LaTeX shown as text: one <math>, no fallback <code>.
            (math_,) = box.find_all("math")
            assert box.find_all("code") == [], (e["id"], "shown as LaTeX text")
            assert math_.attrs["xmlns"] == mathml.MATHML_NS and math_.attrs["display"] == "block"
            assert len(math_.find_all("mi")) > 2 and math_.find_all("mo"), e["id"]
            # The transcription stays readable: as the annotation, and as text under it.
            (annotation,) = math_.find_all("annotation")
            assert annotation.attrs["encoding"] == "application/x-tex"
            assert annotation.text() == latex
        shown = [c.text() for c in row.find_all("details")[0].find_all("code")]
        assert shown == sources, e["id"]


def test_long_equations_are_set_on_several_lines() -> None:
    """Browsers do not break MathML lines: (3.16), (3.18) and (3.21) are set as tables."""
    by_id = {e.id: e for e in EQUATIONS}
    for eq_id, lines in (("(3.16)", 2), ("(3.18)", 2), ("(3.21)", 2), ("(3.10)", 0)):
        tree = parse(str(mathml.mathml(by_id[eq_id].printed)))
        rows = tree.find_all("mtr")
        assert len(rows) == lines, eq_id
        for row in rows:
            assert len(row.find_all("mtd")) == 2
    # Each "=" begins a row of (3.16), under the first.
    tree = parse(str(mathml.mathml(by_id["(3.16)"].printed)))
    starts = [r.find_all("mtd")[1].find_all("mo")[0].text() for r in tree.find_all("mtr")]
    assert starts == ["=", "="]


@pytest.mark.parametrize(
    "latex",
    [
        r"\text{<script>alert(1)</script>}",
        r"x < y \text{ & <img src=x onerror=alert(1)>}",
        r"\text{&#x3C;script&#x3E;}",
        r"\href{javascript:alert(1)}{x}",
        r"\style{background:url(http://127.0.0.1/x)}{x}",
        r"\class{a\"b}{x}",
        r"\color{red\" onmouseover=\"x} y",
    ],
)
def test_equation_markup_is_safe_for_any_latex(latex: str) -> None:
    """latex2mathml's own output would carry the first three as live tags; never ours."""
    text = str(mathml.equation(latex))
    tree = parse(f"<div>{text}</div>")
    allowed = {"div", "code", "semantics", "annotation"} | mathml.ELEMENTS | {"math"}
    assert {n.tag for n in tree.iter()} - {"#document"} <= allowed, text
    for node in tree.iter():
        for name in node.attrs:
            assert name in mathml.ATTRIBUTES | {"xmlns", "class", "encoding"}, (name, text)
    assert "<script" not in text and "<img" not in text
    # Whatever is shown, the source can be read back from the page as it was written.
    sources = [n.text() for n in tree.iter() if n.tag in ("annotation", "code")]
    assert sources == [latex]


def test_a_converter_failure_shows_the_source_as_text(monkeypatch) -> None:
    def broken(latex: str, **kwargs: Any) -> None:
        raise RuntimeError("cannot read")

    monkeypatch.setattr(mathml, "convert_to_element", broken)
    assert mathml.equation("a < b") == '<code class="latex">a &lt; b</code>'


# --- One template family: the cross-check's page. ---


@pytest.fixture(scope="module")
def pendulum() -> Crosscheck:
    return crosscheck.run(erd.find("double_pendulum_simple"), n=50)


def test_both_pages_carry_the_marker_and_the_same_stylesheet(written, pendulum, tmp_path) -> None:
    run_text = written[0].read_text("utf-8")
    xc_text = crosscheck_page.page(pendulum, tmp_path / "x.html", json_path=tmp_path / "x.json")
    css = html.stylesheet()
    assert "validate" in css and ".banner" in css and "math" in css
    for text in (run_text, xc_text):
        assert outputs.PAGE_MARKER in text[:4096]  # where refuse_foreign_page looks
        tree = parse(text)
        styles = tree.find_all("head")[0].find_all("style")
        assert [s.text().strip() for s in styles] == [css]
        assert "<script" not in text and tree.find_all("link") == []
        for section_id in ("verdict", "provenance"):
            tree.by_id(section_id)
        assert tree.find_all("footer")[0].find_all("section")[0].attrs["id"] == "provenance"
    # The template takes the marker from outputs, not a copy of its own.
    template = Path(html.__file__).parent / "templates"
    assert all(outputs.PAGE_MARKER not in p.read_text("utf-8") for p in template.iterdir())


def test_crosscheck_page_says_what_the_json_says(pendulum, tmp_path) -> None:
    page = tmp_path / "crosscheck.html"
    json_path = tmp_path / "crosscheck.json"
    json_path.write_text(pendulum.to_json(), "utf-8")
    doc = json.loads(json_path.read_text("utf-8"))
    tree = parse(crosscheck_page.page(pendulum, page, json_path=json_path))
    assert tree.by_id("verdict-word").text().strip() == ("PASS" if doc["passed"] else "FAIL")
    assert tree.by_id("verdict-line").text() == doc["verdict"]
    assert tree.find_all("title")[0].text().startswith("PASS")
    rows = tree.by_id("checks").find_all("tbody")[0].find_all("tr")
    assert [r.attrs["data-name"] for r in rows] == [c["name"] for c in doc["checks"]]
    for row, check in zip(rows, doc["checks"], strict=True):
        for key in ("value", "tolerance"):
            (cell,) = [c for c in row.find_all("td") if key in c.classes()]
            assert float(cell.attrs["data-value"]) == check[key]
    gaps = {
        r.attrs["data-gap"]: r for r in tree.by_id("gap").find_all("tr") if "data-gap" in r.attrs
    }
    assert float(gaps["as loaded"].find_all("td")[1].attrs["data-value"]) == doc["plain"]["max"]
    # Every effect has its row (those the model does not have folded below the others).
    rows = tree.by_id("attribution").find_all("tr")
    steps = [r.attrs["data-effect"] for r in rows if "data-effect" in r.attrs]
    assert sorted(steps) == sorted(s["effect"] for s in doc["steps"])
    assert tree.by_id("fig-gap").find_all("svg")
    link = tree.by_id("json-link")
    assert (page.parent / link.attrs["href"]).resolve() == json_path.resolve()
    env = doc["environment"]
    provenance_text = " ".join(tree.by_id("provenance").text().split())
    for value in (env["model_path"], env["model_sha256"], env["mujoco"], env["pinocchio"]):
        assert value in provenance_text


def test_crosscheck_page_escapes_a_hostile_model_path_and_joint_name(pendulum) -> None:
    evil = '<b onclick="x()">bold</b> & <i>'
    hostile = dataclasses.replace(
        pendulum,
        model_path=f"/tmp/{evil}/m.urdf",
        joints=(evil, *pendulum.joints[1:]),
        notes=(evil,),
        environment=dataclasses.replace(pendulum.environment, model_path=f"/tmp/{evil}/m.urdf"),
    )
    text = crosscheck_page.page(hostile, Path("page.html"), json_path=None,
                                command=f"validate crosscheck {evil}", date=DATE)  # fmt: skip
    assert "<b onclick" not in text and "<i>" not in text
    assert "&lt;b onclick=&#34;x()&#34;&gt;bold&lt;/b&gt; &amp; &lt;i&gt;" in text
    tree = parse(text)
    assert tree.find_all("b") == [] and tree.find_all("i") == []
    about = " ".join(tree.find_all("p", **{"class": "about"})[0].text().split())
    assert f"/tmp/{evil}/m.urdf" in about and f"joints {evil}, " in about
    assert evil in tree.by_id("checks").text()  # the note, as text
    assert evil in tree.by_id("provenance").text()  # the path and the command, as text
    assert f"validate crosscheck {evil}" in tree.by_id("provenance").text()
    assert "2025-01-31 14:05:09 UTC" in tree.by_id("provenance").text()


def test_solution_verification_table_agrees_with_the_json(written) -> None:
    """One row per refinement (tracking, then both energy residuals), from the JSON."""
    _, doc, tree = written
    refinements = [doc["tracking"]["refinement"], *doc["energy"]["refinements"]]
    rows = tree.by_id("verification").find_all("tbody")[0].find_all("tr")
    assert [r.attrs["data-quantity"] for r in rows] == [r["quantity"] for r in refinements]
    for row, r in zip(rows, refinements, strict=True):
        cells = [c.text().strip() for c in row.find_all("td")]
        order = "at round-off" if r["observed_order"] is None else f"{r['observed_order']:.3f}"
        assert cells[4] == order and cells[5] == str(r["expected_order"]), cells
    assert doc["tracking"]["refinement"]["dts"] == [0.001, 0.0005, 0.00025]


def test_theta1_has_no_360_degree_jump_where_the_path_crosses_minus_x(tmp_path, capsys) -> None:
    # The tip goes from (-0.5, 0.6) to (-0.5, -0.6): atan2(y, x) wraps at t = 0.5 s.
    source = (
        scenario.resources.files("validate.task") / "scenarios" / "example3a.toml"
    ).read_text()
    source = source.replace('name = "example3a"', 'name = "crossing"')
    source = source.replace("start = [1.5, 0.0]", "start = [-0.5, 0.6]")
    source = source.replace("end = [1.5, 1.0]", "end = [-0.5, -0.6]")
    source = source.replace("acceleration = 4.0", "") + "\n[checks]\ntracking_tolerance = 1e-5\n"
    toml = tmp_path / "crossing.toml"
    toml.write_text(source, "utf-8")
    code = main(["run", str(toml), "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert code == 0, printed
    doc = json.loads((tmp_path / "crossing.json").read_text("utf-8"))
    half_turn = math.pi
    table = [row["theta1"] for row in doc["table"]]
    assert np.abs(np.diff(table)).max() < half_turn
    series = np.asarray(doc["series"]["theta"])[:, 0]
    assert np.abs(np.diff(series)).max() < half_turn
    # At the end the tip's polar angle, followed past 180 deg, is 180 + atan2(0.6, 0.5) and
    # (l1 = l2) theta1 = that - theta2 / 2, cos theta2 = (0.61 - 2) / 2: 163.18 deg. The
    # wrapped atan2 made it 360 deg less.
    end = 180 + math.degrees(math.atan2(0.6, 0.5) - math.acos((0.61 - 2) / 2) / 2)
    assert_close(math.degrees(series[-1]), end, atol=1e-9, rtol=0, msg="theta1 at the end")
    # The page's table and the terminal's show the same continuous angles, in degrees.
    rows = parse((tmp_path / "crossing.html").read_text("utf-8")).by_id("book-table")
    shown = [float(c.attrs["data-value"]) for c in rows.find_all("td", data_key="theta1")]
    assert shown == table
    lines = printed[printed.index("Book-style table") :].splitlines()[3 : 3 + len(table)]
    printed_theta1 = [float(line.split()[2]) for line in lines]
    assert_close(printed_theta1, np.degrees(table), atol=5.1e-4, rtol=0, msg="printed theta1")


def test_a_warp_run_page_draws_its_study_without_the_continuous_time_runs(
    example3a_results, tmp_path
) -> None:
    # On MuJoCo Warp the quick study has the held variants only and no continuous-time
    # check (checks/study.NOT_RUN_REASON): the page must draw what ran and say why.
    from validate.checks.check import CheckId
    from validate.checks.study import NOT_RUN_REASON, WARP_EXPLANATION
    from validate.render import study_figures

    study = example3a_results.convergence
    held = tuple(r for r in study.results if r.variant.controls != "stages")
    warp_study = dataclasses.replace(
        study, results=held, engine="warp", fit_floors_m=tuple(3e-6 for _ in study.dts),
        not_run=(("rk4_mjcb_control", "MuJoCo RK4, stage torques by mjcb_control"),),
        not_run_reason=NOT_RUN_REASON, explanation=WARP_EXPLANATION,
    )  # fmt: skip
    checks = tuple(c for c in example3a_results.checks if c.name != CheckId.CONTINUOUS_TIME)
    results = dataclasses.replace(example3a_results, convergence=warp_study, checks=checks)
    page, _ = write_page(results, tmp_path)
    text = page.read_text("utf-8")
    assert 'id="fig-convergence"' in text
    assert "float32 floor of each run" in text and "stage-torque runs are not run" in text
    assert "continuous time:" not in text
    # The caption is the drawn study's: no continuous-time runs, Warp's command for the
    # full study; on another scenario's page, that the full study is Example 3A's.
    caption = study_figures.convergence_figure(results).caption
    assert "continuous-time runs" not in caption and "its run's float32 floor" in caption
    assert caption.endswith(
        "The full study of Example 3A, down to 0.25 ms, is the command "
        "python -m validate convergence --engine warp."
    )
    other = dataclasses.replace(
        results, settings=dataclasses.replace(results.settings, scenario="horizontal")
    )
    caption = study_figures.convergence_figure(other).caption
    assert "quick study of horizontal" in caption and "Example 3A's alone" in caption
    assert "The full study of Example 3A" not in caption
    # MuJoCo C's page keeps its continuous-time runs and the float64 floor.
    caption = study_figures.convergence_figure(example3a_results).caption
    assert "(the two continuous-time runs)" in caption and "round-off floor" in caption
    assert caption.endswith("python -m validate convergence.")
    # The energy figure: a Warp balance whose reruns differ by round-off is float32's
    # floor, not "RK4's fourth-order error" (MuJoCo C's caption keeps that).
    warp_settings = dataclasses.replace(results.settings, engine="warp", precision="float32")
    on_warp = dataclasses.replace(results, settings=warp_settings)
    assert example3a_results.energy.refinements[0].at_roundoff
    caption = study_figures.energy_figure(on_warp).caption
    assert "float32's round-off" in caption and "fourth-order" not in caption
    caption = study_figures.energy_figure(example3a_results).caption
    assert "for RK4, its fourth-order error" in caption and "float32" not in caption


def test_the_engines_figures_label_their_units_tolerances_and_slope(example3a_results) -> None:
    """Radians and metres on axes of their own, each with its check's tolerance, and the
    sweep with its integrator's reference slope; drawn without matplotlib."""
    from validate import sidebyside
    from validate.checks.check import CheckId, Tolerance, make_check
    from validate.engines.engine import EngineInfo
    from validate.render import engines_figures

    t = np.linspace(0.0, 1.0, 201)
    small = 1e-7 * (1 + t)
    series = sidebyside.SideSeries(t, np.c_[small, small], 2 * small, 3 * small, 4 * small)
    dts = (0.025, 0.01, 0.005, 0.0025)
    c = tuple(1e-3 * (h / 0.025) ** 2 for h in dts)
    sweep = sidebyside.Sweep(dts, c, tuple(max(e, 3e-5) for e in c), c, 2, 2.0, 2.0, 3e-5,
                             0.005, "Warp's float32 state")  # fmt: skip
    checks = tuple(
        make_check(name, 2e-7, Tolerance(tol, unit, "r"), meaning="m", detail="d")
        for name, tol, unit in [
            (CheckId.ENGINES_THETA, 1e-5, "rad"),
            (CheckId.ENGINES_EE, 3e-5, "m"),
        ]
    )
    r = sidebyside.SideBySide(
        "example3a", "T", 0.001, "rk4", "pos",
        (EngineInfo("mujoco", "4.2.0", "float64", "cpu"),
         EngineInfo("warp", "4.2.0", "float32", "cpu")),
        1e-5, 120.0, series, sweep, checks, example3a_results.environment,
    )  # fmt: skip
    difference, _, swept = engines_figures.figures(r)
    for text in ("joint angle [rad]", "end effector [m]", "tolerance 1 × 10⁻⁵ rad",
                 "tolerance 3 × 10⁻⁵ m"):  # fmt: skip
        assert text in difference.svg, text
    assert "1 × 10⁻⁵ rad" in difference.caption and "3 × 10⁻⁵ m" in difference.caption
    assert "slope 2 (dt²)" in swept.svg and "float32 floor 3 × 10⁻⁵ m" in swept.svg
    assert "dt [ms]" in swept.svg and "max |EE − path| [m]" in swept.svg
    assert "matplotlib" not in difference.svg + swept.svg
