"""Input checks shared by the robot functions: batch shapes and finite values.

The one-configuration fast paths of ``RedArm`` test ``is_float_array`` (a float64 array of the
exact shape, nothing to convert) and let their kernel check finiteness with ``copy_finite``; any
other input, or a NaN, goes through ``as_batch`` and friends, which raise the errors.
"""

from __future__ import annotations

import math

import numpy as np

from redarm_gym.robot.kernel_cache import njit

_FLOAT64 = np.dtype(np.float64)


def is_float_array(x: object, shape: tuple[int, ...]) -> bool:
    """True if x is already a float64 ``numpy.ndarray`` of this shape (nothing to convert)."""
    return type(x) is np.ndarray and x.dtype is _FLOAT64 and x.shape == shape


def are_float_vectors(a: object, b: object, c: object, n: int) -> bool:
    """``is_float_array`` of (n,) for three arrays at once (one call: this is a hot path)."""
    nd, f64, shape = np.ndarray, _FLOAT64, (n,)
    return (type(a) is nd and type(b) is nd and type(c) is nd and a.dtype is f64
            and b.dtype is f64 and c.dtype is f64 and a.shape == shape and b.shape == shape
            and c.shape == shape)


@njit(nogil=True)
def copy_finite(x: np.ndarray, row: np.ndarray) -> bool:
    """Copy the 1-D array x into row (same size); False if any value is NaN or inf."""
    finite = True
    for i in range(x.shape[0]):
        row[i] = x[i]
        finite = finite and math.isfinite(x[i])
    return finite


def _float_array(x: object, name: str) -> np.ndarray:
    """``x`` as a float64 array; ValueError naming ``name`` if it is not numeric."""
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array, got {type(x).__name__}") from None


def as_batch(x: object, name: str, trailing: tuple[int, ...] = (6,)) -> tuple[np.ndarray, tuple]:
    """Return ``x`` as a C-contiguous float64 array of shape (N, *trailing) and its batch shape.

    Raises ``ValueError`` naming ``name`` when the trailing shape is wrong or a value is NaN/inf.
    """
    arr = _float_array(x, name)
    nt = len(trailing)
    if arr.ndim < nt or arr.shape[arr.ndim - nt:] != trailing:
        raise ValueError(
            f"{name} must have shape (..., {', '.join(map(str, trailing))}), got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf values")
    batch_shape = arr.shape[: arr.ndim - nt]
    return np.ascontiguousarray(arr.reshape((-1, *trailing))), batch_shape


def as_target(x: object, name: str = "target") -> tuple[np.ndarray, tuple]:
    """A tool target as (N, 3) positions [m] or (N, 4, 4) homogeneous poses, and its batch shape.

    Poses must be rigid transforms (orthonormal rotation, det +1, last row 0 0 0 1, to 1e-6).
    """
    arr = _float_array(x, name)
    if arr.ndim >= 2 and arr.shape[-2:] == (4, 4):
        poses, batch = as_batch(arr, name, (4, 4))
        rot = poses[:, :3, :3]
        ortho = np.abs(np.einsum("nij,nik->njk", rot, rot) - np.eye(3)).max(axis=(1, 2))
        bottom = np.abs(poses[:, 3] - (0.0, 0.0, 0.0, 1.0)).max(axis=1)
        if np.any(ortho > 1e-6) or np.any(bottom > 1e-12) or np.any(np.linalg.det(rot) < 0):
            raise ValueError(f"{name} poses must be rigid transforms (orthonormal rotation with "
                             "det +1, last row 0 0 0 1)")
        return poses, batch
    if arr.ndim >= 1 and arr.shape[-1] == 3:
        return as_batch(arr, name, (3,))
    raise ValueError(f"{name} must be a position (..., 3) [m] or a pose (..., 4, 4), "
                     f"got shape {arr.shape}")


def broadcast_q(q: object, name: str, n: int) -> np.ndarray:
    """A configuration (6,) or a batch that flattens to (n, 6), as a float64 array (n, 6)."""
    q2d, _ = as_batch(q, name)
    if q2d.shape[0] == 1:
        return np.repeat(q2d, n, axis=0)
    if q2d.shape[0] != n:
        raise ValueError(f"{name} must have shape (6,) or the target's batch shape + (6,), "
                         f"got {np.shape(q)} for {n} targets")
    return q2d


@njit(nogil=True)
def finite_row(x: np.ndarray) -> tuple[np.ndarray, bool]:
    """The 1-D array x as a fresh (1, n) array, and whether all its values are finite."""
    row = np.empty((1, x.shape[0]))
    return row, copy_finite(x, row[0])
