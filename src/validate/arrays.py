"""Array types shared by the modules."""

from typing import Any

import numpy as np
from numpy.typing import NDArray

# Any floating dtype: numpy's linear algebra is typed as returning floating[Any].
FloatArray = NDArray[np.floating[Any]]
