"""Small array helpers shared by the result objects."""

from __future__ import annotations

import numpy as np


def readonly_copy(x: object, dtype: type | None = None) -> np.ndarray:
    """A C-contiguous copy of ``x`` that cannot be written to (results never alias their inputs)."""
    arr = np.array(x, dtype=dtype, copy=True, order="C")
    arr.setflags(write=False)
    return arr
