"""One formatter for the numbers and the plain-text notation the harness writes, shared
by the pages and the terminal.

The checks write their details and reasons as plain text, for the terminal and the JSON
(`N*m`, `kg*m^2`, `dt -> 0`, `tau1`, `10 x 1000 x eps`, `1.28e-09`, Python's
`(0.0, 0.0, -9.81)`). The pages typeset the same strings at render time (`text`): N·m,
kg·m², dt → 0, τ₁, 10 × 1000 × ε, 1.28 × 10⁻⁹, (0, 0, −9.81) with a true minus, code
names as code. The checks' strings stay as they are (the tests and the JSON hold them).

Numbers: `number` (a page) and `plain` (a terminal) follow one rule, `_parts`: three
significant digits, without a power of ten from 10⁻³ to 10⁴ and for integers below 10⁶,
and a failing value beside its tolerance in one notation (`pair`, `plain_pair`) with how
many times over it is (`over`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable

from markupsafe import Markup, escape

MINUS = "\N{MINUS SIGN}"
_THIN = "&#8239;"  # narrow no-break space, around the × of a power of ten


def _plain_range(x: float) -> bool:
    """Whether `x` reads best without a power of ten."""
    return not math.isfinite(x) or (x.is_integer() and abs(x) < 1e6) or 1e-3 <= abs(x) < 1e4


def _parts(x: float, digits: int, scientific: bool) -> tuple[str, int | None]:
    """`x` (finite) as its mantissa text (ASCII '-') and power of ten, None for none."""
    if x == 0 or (not scientific and x.is_integer() and abs(x) < 1e6):
        return f"{x:.0f}", None
    if not scientific and 1e-3 <= abs(x) < 1e4:
        # 6432.1 -> 6430, not the 6.43e+03 that "g" gives past `digits` integer digits.
        places = digits - 1 - math.floor(math.log10(abs(x)))
        return (
            f"{round(x, places):.{max(places, 0)}f}" if places <= 0 else f"{x:.{digits}g}"
        ), None
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    return mantissa.rstrip("0").rstrip("."), int(exponent)


def _power_html(mantissa: str, exponent: int | None) -> str:
    text = mantissa.replace("-", MINUS)
    if exponent is None:
        return text
    return f"{text}{_THIN}×{_THIN}10<sup>{str(exponent).replace('-', MINUS)}</sup>"


def number(x: float, digits: int = 3, *, scientific: bool = False) -> Markup:
    """A measured value for a page: 3 significant digits, powers of ten as superscripts
    (always, with `scientific`, for a nonzero finite `x`), a true minus sign."""
    x = float(x)
    if not math.isfinite(x):
        return Markup("not finite") if math.isnan(x) else Markup("infinite")
    return Markup(_power_html(*_parts(x, digits, scientific)))


def plain(x: float, digits: int = 3, *, scientific: bool = False) -> str:
    """The same value for a terminal, by the same rule as `number`: 6430, 0.284,
    1.12e-03."""
    x = float(x)
    if not math.isfinite(x):
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    mantissa, exponent = _parts(x, digits, scientific)
    return mantissa if exponent is None else f"{mantissa}e{exponent:+03d}"


def _scientific(value: float, tolerance: float) -> bool:
    return not (_plain_range(float(value)) and _plain_range(float(tolerance)))


def pair(value: float, tolerance: float) -> tuple[Markup, Markup]:
    """A check's value and tolerance in one notation: both plain, or both with powers of
    ten when either needs one, so 1.12 × 10⁻³ stands beside 1 × 10⁻⁶, not 0.00112."""
    scientific = _scientific(value, tolerance)
    return number(value, scientific=scientific), number(tolerance, scientific=scientific)


def plain_pair(value: float, tolerance: float) -> tuple[str, str]:
    """`pair` for a terminal: 1.12e-03 beside 1e-06."""
    scientific = _scientific(value, tolerance)
    return plain(value, scientific=scientific), plain(tolerance, scientific=scientific)


def _ratio(value: float, tolerance: float, big: Callable[[float], str]) -> str:
    """How many times its tolerance a failing value is, three significant digits written
    out (1120, 1.5; `big` writes a ratio beyond a million), or "" where no ratio says it
    (a value within, not finite, or a zero tolerance)."""
    value, tolerance = float(value), float(tolerance)
    if not (math.isfinite(value) and tolerance > 0 and value > tolerance):
        return ""
    ratio = value / tolerance
    if ratio >= 1e6:
        return big(ratio)
    decimals = 2 - math.floor(math.log10(ratio))
    text = f"{round(ratio, decimals):.{max(decimals, 0)}f}"
    return text.rstrip("0").rstrip(".") if "." in text else text


def over(value: float, tolerance: float) -> str:
    """A page's "×1120 the tolerance" for a failing value, or ""."""
    ratio = _ratio(value, tolerance, number)
    return f"×{ratio} the tolerance" if ratio else ""


def plain_over(value: float, tolerance: float) -> str:
    """The terminal's "x1120 the tolerance" for a failing value, or ""."""
    ratio = _ratio(value, tolerance, plain)
    return f"x{ratio} the tolerance" if ratio else ""


def unit(text: str) -> str:
    """A unit as typeset: N*m -> N·m, m/s^2 -> m/s²."""
    return text.replace("*", "·").replace("^2", "²")


# --- the plain-text notation of the checks' details and reasons, typeset ---------------

_NUM = r"-?\d+(?:\.\d+)?(?:e[+-]?\d+)?"
_SUPERSCRIPT = str.maketrans("0123456789-+", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺")
_SUBSCRIPT = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
_GREEK = {"tau": "τ", "theta": "θ", "omega": "ω", "alpha": "α", "eps": "ε", "pi": "π"}
_SYMBOLS = {"->": "→", "<-": "←", "<=": "≤", ">=": "≥", "!=": "≠", "~": "≈"}
# An option's value, shown with it as code: a number, or one of the choices' words.
_VALUE = r"(?: (?:[\w./+-]*\d[\w./+-]*|euler|implicitfast|mujoco|warp|pos|neg)\b)?"

# Tried at each place from left to right; the first alternative that matches there wins.
# The lookahead skips, at one test, the places no alternative starts at (inside a word).
_TOKEN = re.compile(
    r"(?=[\[(\d^_~<>!*x-]| [x*-] |\b[A-Za-z])(?:"
    + "|".join(
        [
            rf"(?P<vector>[\[(]{_NUM}(?:, {_NUM})+[\])])",
            r"(?P<sci>(?<![\w.])-?\d+(?:\.\d+)?e[+-]?\d+\b)",
            r"(?P<power>(?<=[\w)|])\^(?:\{[^{}]*\}|-?\d+))",
            r"(?P<sub>(?<=[A-Za-z])_\{[^{}]*\})",
            r"(?P<sigma>\bsigma_min\b)",
            rf"(?P<option>(?<![\w-])--[a-z][\w-]*{_VALUE})",
            r"(?P<code>\[checks\] \w+|\b(?:[A-Za-z]\w*/)*[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)+\b)",
            r"(?P<greek>\b(?:tau|theta|omega|alpha)(?:\d{1,2})?\b|\b(?:eps|pi)\b)",
            r"(?P<dots>\bqdd?\b)",
            r"(?P<sqrt>\bsqrt\((?:[^()]|\([^()]*\))*\))",
            r"(?P<symbol>->|<-|<=|>=|!=|~(?=\d))",
            r"(?P<times> x (?![=<>,)])|(?<=\d)x\b|(?<=[\s(])x(?=\d))",
            r"(?P<dot>(?<=[A-Za-z0-9)])\*(?=[A-Za-z(])| \* )",
            r"(?P<minus>(?<![\w)\]-])-(?=[\d.(]|[A-Za-z](?![\w-])|pi\b)| - )",
        ]
    )
    + ")"
)


def _numeral(text: str) -> str:
    """A number written by the checks, typeset with its own digits: 0.0 -> 0, -9.81 ->
    −9.81, 1.28e-09 -> 1.28 × 10⁻⁹."""
    mantissa, _, exponent = text.partition("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    if mantissa in ("-0", ""):
        mantissa = "0"
    return _power_html(mantissa, int(exponent) if exponent else None)


def _token(kind: str, s: str) -> str:
    """The HTML of one matched piece of notation (`s` raw; the result escaped)."""
    if kind == "vector":
        return "(" + ", ".join(_numeral(x) for x in s[1:-1].split(", ")) + ")"
    if kind == "sci":
        return _numeral(s)
    if kind == "power":
        body = s[1:].strip("{}")
        if re.fullmatch(r"-?\d+", body):
            return body.translate(_SUPERSCRIPT)
        return f"<sup>{escape(body)}</sup>"
    if kind == "sub":
        return f"<sub>{escape(s[2:-1])}</sub>"
    if kind == "sigma":
        return "σ<sub>min</sub>"
    if kind in ("option", "code"):
        return f"<code>{escape(s)}</code>"
    if kind == "greek":
        name = s.rstrip("0123456789")
        return _GREEK[name] + s[len(name) :].translate(_SUBSCRIPT)
    if kind == "dots":
        return "q\N{COMBINING DIAERESIS}" if s == "qdd" else "q\N{COMBINING DOT ABOVE}"
    if kind == "sqrt":
        inner = s[5:-1]
        simple = re.fullmatch(r"\w+", inner)
        return "√" + (str(typeset(inner)) if simple else f"({typeset(inner)})")
    if kind == "symbol":
        return _SYMBOLS[s]
    if kind == "times":
        return s.replace("x", "×")
    if kind == "dot":
        return " × " if s == " * " else "·"
    return s.replace("-", MINUS)  # minus


# Kept on one line: a number and its unit, a symbol and the relation after it (dt → 0).
_UNIT = r"(?:ms|m|s|J|N·m|N|rad|kg·m²|kg|deg|µm|m/s²|rad/s²|rad/s)(?![\w·/])"
_NO_BREAK = re.compile(rf"(?:(?<=\d)|(?<=</sup>)) (?={_UNIT})| (?=[→≤≥≈=] )")


def typeset(text: str) -> Markup:
    """A check's plain text (a detail, a reason, a meaning) as HTML text for a page:
    escaped, with the harness's notation typeset (see the module's docstring)."""
    out: list[str] = []
    end = 0
    for m in _TOKEN.finditer(text):
        out += [str(escape(text[end : m.start()])), _token(str(m.lastgroup), m.group())]
        end = m.end()
    out.append(str(escape(text[end:])))
    return Markup(_NO_BREAK.sub("\N{NO-BREAK SPACE}", "".join(out)))


def typeset_plain(text: str) -> str:
    """`typeset` for where no markup goes (a page's <title>): the same characters, powers
    of ten as superscript digits and no tags (the caller escapes)."""
    html = re.sub(
        r"<sup>([−\d]+)</sup>", lambda m: m.group(1).translate(_SUPERSCRIPT_MINUS), typeset(text)
    )
    return Markup(html).striptags()


_SUPERSCRIPT_MINUS = str.maketrans("0123456789−", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
