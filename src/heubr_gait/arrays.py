"""Small array helpers shared by the result objects."""

from __future__ import annotations

import numpy as np


def readonly_copy(x: object, dtype: type | None = None) -> np.ndarray:
    """A C-contiguous copy of ``x`` that cannot be written to (results never alias their inputs)."""
    arr = np.array(x, dtype=dtype, copy=True, order="C")
    arr.setflags(write=False)
    return arr


def readonly(x: object, dtype: type | None = None) -> np.ndarray:
    """``x`` itself if nothing can write to it, else :func:`readonly_copy`.

    Nothing can write to a read-only, C-contiguous array that owns its data, or to a read-only view of all of
    such an array. For passing one result's arrays on to another, or an array made for a result, without
    copying it. A view of part of an array is copied
    (a result must not keep a larger array alive).
    """
    if isinstance(x, np.ndarray) and not x.flags.writeable and x.flags.c_contiguous:
        if dtype is None or x.dtype == dtype:
            base = x.base
            if x.flags.owndata:
                return x
            if (
                isinstance(base, np.ndarray)
                and base.flags.owndata
                and not base.flags.writeable
                and base.nbytes == x.nbytes
            ):
                return x
    return readonly_copy(x, dtype)
