"""Input checks shared by the robot functions: batch shapes and finite values."""

from __future__ import annotations

import numpy as np


def as_batch(x: object, name: str, trailing: tuple[int, ...] = (6,)) -> tuple[np.ndarray, tuple]:
    """Return ``x`` as a C-contiguous float64 array of shape (N, *trailing) and its batch shape.

    Raises ``ValueError`` naming ``name`` when the trailing shape is wrong or a value is NaN/inf.
    """
    arr = np.asarray(x, dtype=np.float64)
    nt = len(trailing)
    if arr.ndim < nt or arr.shape[arr.ndim - nt:] != trailing:
        raise ValueError(
            f"{name} must have shape (..., {', '.join(map(str, trailing))}), got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf values")
    batch_shape = arr.shape[: arr.ndim - nt]
    return np.ascontiguousarray(arr.reshape((-1, *trailing))), batch_shape
