"""`python -m validate compare A.json B.json`: two results files of one command compared,
check by check and number by number, each number against its own round-off bound.

It reads JSON only (no engine is imported): :mod:`.files` reads and refuses the files,
:mod:`.bounds` derives each file's bounds from the scales it carries (the rules are in
:mod:`validate.checks.tolerances_compare`), :mod:`.evidence` compares. See docs/compare.md.
"""

from validate.compare.evidence import Comparison, Row, compare
from validate.compare.files import Side, load

__all__ = ["Comparison", "Row", "Side", "compare", "load"]
