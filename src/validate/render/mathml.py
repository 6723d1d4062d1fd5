"""The book's printed equations as MathML, which browsers typeset natively.

latex2mathml converts the LaTeX transcriptions to a MathML element tree. Its own string
output is not safe to embed: it un-escapes the serialised XML, so `\\text{<script>}` comes
out as a live `<script>` tag, and `\\href`, `\\style` and `\\class` come out as attributes.
So the tree is serialised here instead, against an allowlist: presentation-MathML
elements and layout attributes only, every text and attribute value escaped. Anything
outside the allowlist (or LaTeX the converter rejects) gives no MathML at all, and the
page shows the LaTeX source as escaped text instead.

Each `<math>` carries its LaTeX source as an `annotation`, so the transcription can be
checked (and copied) from the page.
"""

from __future__ import annotations

import html
import re
from xml.etree.ElementTree import Element, SubElement

from latex2mathml.converter import convert_to_element
from markupsafe import Markup, escape

MATHML_NS = "http://www.w3.org/1998/Math/MathML"

# Presentation MathML (MathML Core and the few elements latex2mathml adds); no element
# that links, loads or runs anything.
ELEMENTS = frozenset(
    (
        *("mrow", "mi", "mn", "mo", "ms", "mtext", "mspace", "msub", "msup", "msubsup"),
        *("mover", "munder", "munderover", "mfrac", "msqrt", "mroot", "mstyle", "mpadded"),
        *("mphantom", "menclose", "mtable", "mtr", "mtd", "mmultiscripts", "mprescripts"),
        "none",
    )
)
# Layout attributes only: no href, style, class, id, colours or event handlers.
ATTRIBUTES = frozenset(
    (
        *("display", "stretchy", "accent", "accentunder", "fence", "separator", "form"),
        *("largeop", "movablelimits", "symmetric", "lspace", "rspace", "minsize", "maxsize"),
        *("mathvariant", "displaystyle", "scriptlevel", "linethickness", "width", "height"),
        *("depth", "voffset", "columnalign", "columnspacing", "rowspacing", "columnlines"),
        *("rowlines", "frame", "framespacing", "notation"),
    )
)
# Keywords, numbers and lengths, e.g. "false", "0.167em", "-1", "center left".
_VALUE = re.compile(r"[A-Za-z0-9.+\- %]{0,64}")
# latex2mathml writes symbols as character references inside the element text.
_CHAR_REF = re.compile(r"&#(?:x([0-9A-Fa-f]{1,6})|([0-9]{1,7}));")


class UnsafeMathMLError(ValueError):
    """The converter's tree holds an element or attribute outside the allowlist."""


def _text(raw: str | None) -> str:
    """Element text as escaped markup: character references resolved, then escaped."""
    if not raw:
        return ""

    def char(m: re.Match[str]) -> str:
        code = int(m.group(1), 16) if m.group(1) else int(m.group(2))
        if code == 0 or code > 0x10FFFF or 0xD800 <= code <= 0xDFFF:
            raise UnsafeMathMLError(f"character reference {m.group(0)} is no character")
        return chr(code)

    return str(escape(_CHAR_REF.sub(char, raw)))


def _serialise(node: Element, out: list[str]) -> None:
    tag = node.tag
    if tag not in ELEMENTS:
        raise UnsafeMathMLError(f"element <{tag}> is not allowed")
    attrs = []
    for name, value in node.attrib.items():
        if name not in ATTRIBUTES or not _VALUE.fullmatch(value):
            raise UnsafeMathMLError(f"attribute {name}={value!r} on <{tag}> is not allowed")
        attrs.append(f' {name}="{escape(value)}"')
    out.append(f"<{tag}{''.join(attrs)}>{_text(node.text)}")
    for child in node:
        _serialise(child, out)
        out.append(_text(child.tail))
    out.append(f"</{tag}>")


# --- Line breaking. Browsers do not break MathML lines, so a long equation is set as
# an mtable here, as a book sets it: one row per "=" (the left side in its own column,
# each "=" under the first), and a row too long for the column broken before a "+" or
# "−" outside any brackets, continued indented.

# The width one row may take [em] by the estimate below, which runs up to a fifth short:
# the equation column of the run page at 1366 px is some 42 em.
WIDTH_EM = 34.0
_OPEN, _CLOSE = frozenset("([{"), frozenset(")]}")
_RELATIONS = frozenset("=")
_TERMS = frozenset("+−-")
_SCRIPT = 0.7  # scripts are set at about 70 %


def _operator(node: Element) -> str | None:
    """The text of an `<mo>`, else None."""
    return html.unescape(node.text or "") if node.tag == "mo" else None


def _width(node: Element) -> float:
    """A rough width of `node` [em]: enough to choose where to break, not to lay out."""
    if node.tag in ("msub", "msup", "msubsup", "munder", "mover", "munderover"):
        base, *scripts = list(node)
        if node.tag in ("mover", "munder"):
            return _width(base)
        return _width(base) + _SCRIPT * max((_width(s) for s in scripts), default=0.0)
    own = len(html.unescape(node.text or "")) * 0.55
    if node.tag == "mo":
        own += 0.5  # the spaces either side of an operator
    return own + sum(_width(child) for child in node)


def _split(items: list[Element], at: frozenset[str]) -> list[list[Element]]:
    """`items` cut before each operator in `at` that stands outside any brackets."""
    parts: list[list[Element]] = [[]]
    depth = 0
    for item in items:
        op = _operator(item)
        if op in _CLOSE:
            depth -= 1
        if depth == 0 and op in at and parts[-1]:
            parts.append([])
        if op in _OPEN:
            depth += 1
        parts[-1].append(item)
    return parts


def _row(items: list[Element]) -> Element:
    row = Element("mrow")
    row.extend(items)
    return row


def _lines(items: list[Element], room: float) -> list[list[Element]]:
    """`items` in lines of at most `room` [em], broken before "+" or "−" (greedy)."""
    lines: list[list[Element]] = []
    for term in _split(items, _TERMS):
        if lines and sum(map(_width, lines[-1] + term)) <= room:
            lines[-1] += term
        else:
            lines.append(list(term))
    return lines


def layout(row: Element, room: float = WIDTH_EM) -> Element:
    """The equation `row` (an mrow) as it is if it fits in `room` [em], else as an mtable."""
    items = list(row)
    if sum(map(_width, items)) <= room:
        return row
    lhs, *sides = _split(items, _RELATIONS)
    if not sides:  # no "=": one side, broken at its terms
        lhs, sides = [], [lhs]
    table = Element("mtable", columnalign="right left", columnspacing="0", displaystyle="true")
    for side in sides:
        for k, line in enumerate(_lines(side, room - sum(map(_width, lhs)))):
            tr = SubElement(table, "mtr")
            SubElement(tr, "mtd").append(_row(lhs))
            lhs = []  # the left side is written once, on the first row
            right = SubElement(tr, "mtd")
            if k > 0:  # a continued line: indented, its sign an operator between terms
                SubElement(right, "mspace", width="1em")
                line[0].set("form", "infix")
            right.append(_row(line))
    return table


def mathml(latex: str, *, display: str = "block") -> Markup:
    """`latex` as a `<math>` element with its source as annotation, safe to embed.

    Raises:
        UnsafeMathMLError: the conversion yields anything outside the allowlist.
        Exception: whatever latex2mathml raises for LaTeX it cannot read.
    """
    if display not in ("block", "inline"):
        raise ValueError(f"display must be block or inline, not {display!r}")
    root = convert_to_element(latex, display=display)
    if root.tag != "math" or root.attrib != {"xmlns": MATHML_NS, "display": display}:
        raise UnsafeMathMLError(f"unexpected root <{root.tag} {root.attrib}>")
    if (root.text and root.text.strip()) or len(root) != 1 or root[0].tag != "mrow":
        raise UnsafeMathMLError("unexpected content of <math>")
    out: list[str] = []
    _serialise(layout(root[0]) if display == "block" else root[0], out)
    return Markup(
        f'<math xmlns="{MATHML_NS}" display="{display}"><semantics>{"".join(out)}'
        f'<annotation encoding="application/x-tex">{escape(latex)}</annotation>'
        "</semantics></math>"
    )


def equation(latex: str) -> Markup:
    """A printed equation for the page: typeset as MathML, else its LaTeX source as text."""
    try:
        return mathml(latex)
    except Exception:  # any failure of the converter shows the source, never breaks the page
        return Markup('<code class="latex">{}</code>').format(latex)
