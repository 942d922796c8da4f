"""Small array helpers shared by the result objects."""

from __future__ import annotations

import numpy as np


def readonly_copy(x: object, dtype: type | None = None) -> np.ndarray:
    """A C-contiguous copy of ``x`` that cannot be written to (results never alias their inputs)."""
    arr = np.array(x, dtype=dtype, copy=True, order="C")
    arr.setflags(write=False)
    return arr


def readonly(x: object, dtype: type | None = None) -> np.ndarray:
    """``x`` itself if it is already a read-only, C-contiguous array that owns its data (as the arrays of the
    result objects are: nothing writes to it without re-enabling writes on purpose), else
    :func:`readonly_copy`. For passing one result's arrays on to another without copying them."""
    if (
        isinstance(x, np.ndarray)
        and not x.flags.writeable
        and x.flags.owndata
        and x.flags.c_contiguous
        and (dtype is None or x.dtype == dtype)
    ):
        return x
    return readonly_copy(x, dtype)
