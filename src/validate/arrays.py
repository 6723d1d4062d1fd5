"""Array types shared by the modules, and the decimation of long time series."""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

# Any floating dtype: numpy's linear algebra is typed as returning floating[Any].
IntArray = NDArray[np.intp]  # indices
BoolArray = NDArray[np.bool_]  # masks
FloatArray = NDArray[np.floating[Any]]


# A time series in the JSON results has at most this many rows, whatever the dt, so
# that the results stay under 2 MB. A row of the run's series and its energy balance is
# 40 numbers: with every number at its longest (24 characters, "-1.2345678901234567e-100")
# and the indented JSON's lines and brackets, ~1.3 kB, so that the whole results file is
# ~1.6 MB at 1200 rows (tests/test_bounded_outputs.py builds that worst case and holds it
# under 2 MB). The full series go to --series PATH.npz.
MAX_ROWS = 1200


@dataclass(frozen=True)
class Decimation:
    """Which rows of a time series of `of` rows are kept.

    Kept are the first and the last row, every `every`-th row from the first, and each
    row where a column's component reaches its largest or smallest value (or first is
    NaN), so every maximum and minimum of the kept rows is the full series' own.

    Attributes:
        every: The stride of the regular rows (1 keeps every row).
        index: The kept rows, sorted, shape (rows,); `index[i]` is the step of row i.
        of: Number of rows of the full series.
    """

    every: int
    index: NDArray[np.intp]
    of: int

    @property
    def rows(self) -> int:
        return len(self.index)

    def json_fields(self) -> dict[str, Any]:
        """The JSON form: the keys docs/json.md documents."""
        return {
            "every": self.every,
            "rows": self.rows,
            "of": self.of,
            "max_rows": MAX_ROWS,
            "index": self.index,
        }


def decimation(n: int, columns: Sequence[NDArray[Any]], *, max_rows: int = MAX_ROWS) -> Decimation:
    """The rows of an n-row series to keep: at most `max_rows`, every extreme among them.

    Args:
        n: Number of rows.
        columns: Arrays of shape (n,) or (n, k); the rows of each component's largest and
            smallest value (the first of them) are kept, and its first NaN if any, so
            max, min and max |x| of the kept rows equal the full series' exactly.
        max_rows: Upper bound on the rows kept.

    Raises:
        ValueError: when the extremes alone leave no room for the regular rows.
    """
    if n <= max_rows:
        return Decimation(every=1, index=np.arange(n), of=n)
    extremes: list[int] = []
    for column in columns:
        values = np.asarray(column, dtype=float).reshape(n, -1)
        nan = np.isnan(values)
        extremes += np.argmax(np.where(nan, -np.inf, values), axis=0).tolist()
        extremes += np.argmin(np.where(nan, np.inf, values), axis=0).tolist()
        extremes += [int(np.argmax(nan[:, j])) for j in range(values.shape[1]) if nan[:, j].any()]
    special = np.unique([0, n - 1, *extremes])
    room = max_rows - len(special)  # for the regular rows 0, k, 2k, ... (0 counted twice)
    if room < 1:
        raise ValueError(f"{len(special)} extreme rows leave no room in {max_rows} rows")
    every = -(-(n - 1) // room)  # ceil: rows k, 2k, ... < n - 1 number at most `room`
    index = np.union1d(np.arange(0, n, every), special)
    return Decimation(every=every, index=index, of=n)
