"""Input checking of waypoint paths."""

from __future__ import annotations

import numba
import numpy as np

from trajectory.errors import InvalidWaypointsError

MERGE_DISTANCE = 1e-9  # [rad or m] consecutive waypoints closer than this are merged


def clean_waypoints(waypoints: object, dof: int | None = None) -> np.ndarray:
    """Return the waypoints as an (M, dof) float array with repeated consecutive points merged.

    Raises :class:`InvalidWaypointsError` on a wrong shape, NaN/inf, or fewer than 2 distinct
    points. Two consecutive waypoints closer than ``MERGE_DISTANCE`` (Euclidean, joint space)
    count as one.
    """
    arr = np.asarray(waypoints, dtype=float)
    if arr.ndim != 2 or (dof is not None and arr.shape[1] != dof):
        raise InvalidWaypointsError(
            f"waypoints must have shape (M, {dof if dof is not None else 'dof'}), "
            f"got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.unique(np.nonzero(~np.isfinite(arr))[0])
        raise InvalidWaypointsError(f"waypoints contain NaN or inf (rows {bad.tolist()})")
    if arr.shape[0] < 2:
        raise InvalidWaypointsError(f"need at least 2 waypoints, got {arr.shape[0]}")
    keep = [0]
    for i in range(1, arr.shape[0]):
        if np.linalg.norm(arr[i] - arr[keep[-1]]) > MERGE_DISTANCE:
            keep.append(i)
    if len(keep) < 2:
        raise InvalidWaypointsError(
            "need at least 2 distinct waypoints; all given waypoints coincide"
        )
    out = arr[keep].copy()
    out[-1] = arr[-1]  # the last given point is the goal, exactly
    return out


def polyline_deviation(points: np.ndarray, waypoints: np.ndarray) -> np.ndarray:
    """Euclidean joint-space distance of each point (N, dof) to the polyline (M, dof).

    Returns (N,) distances [mixed rad/m: the Euclidean norm of the joint-space difference].
    """
    w = np.ascontiguousarray(waypoints, dtype=float)
    pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, w.shape[1]))
    return _polyline_distance(pts, w)


@numba.njit(cache=True)
def _polyline_distance(pts: np.ndarray, w: np.ndarray) -> np.ndarray:  # pragma: no cover
    n, dof = pts.shape
    m = w.shape[0]
    out = np.empty(n)
    for i in range(n):
        best = np.inf
        for k in range(m - 1):
            dot = 0.0
            len2 = 0.0
            for d in range(dof):
                seg = w[k + 1, d] - w[k, d]
                dot += (pts[i, d] - w[k, d]) * seg
                len2 += seg * seg
            lam = 0.0 if len2 == 0.0 else min(1.0, max(0.0, dot / len2))
            dist2 = 0.0
            for d in range(dof):
                diff = pts[i, d] - (w[k, d] + lam * (w[k + 1, d] - w[k, d]))
                dist2 += diff * diff
            best = min(best, dist2)
        out[i] = np.sqrt(best)
    return out
