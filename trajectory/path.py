"""Geometric path through waypoints: straight segments joined by C2 polynomial blends.

At an interior waypoint w with unit directions y1 (into w) and y2 (out of w) the corner is
replaced, over x in [-l, l], by

    B(x) = w + x y1 + phi(x) (y2 - y1),   phi(x) = l g(u),  u = (x + l) / (2 l),  g = 2u^3 - u^4,

a smooth "ramp" (phi = 0, phi' = 0, phi'' = 0 at x = -l; phi = l, phi' = 1, phi'' = 0 at
x = l). The path is therefore C2: position, tangent and curvature are continuous, so a
jerk-limited motion can follow it without stopping (circular blends have curvature jumps).

Deviation: for x <= 0, B(x) - (w + x y1) = phi(x)(y2 - y1); for x >= 0,
B(x) - (w + x y2) = (phi(x) - x)(y2 - y1); both are at most phi(0) |y2 - y1| = (3 l / 16) |y2 - y1|.
So l = min(|w - w_prev| / 2, |w_next - w| / 2, 16 delta / (3 |y2 - y1|)) keeps every point of the
path within ``delta`` of the piecewise-linear path, and blends of neighbouring corners never
overlap. Near-reversals (angle > pi - REVERSAL_ANGLE) are not blended: the path has a cusp
there and the parameterisation stops at it (``cusps``).

The parameter s is arc length on the lines and x + l (not arc length) in the blends; it
implements (duck-typed) toppra's ``AbstractGeometricPath`` interface (``__call__(s, order)``,
``dof``, ``path_interval``) without importing toppra.
"""

from __future__ import annotations

import math

import numba
import numpy as np

REVERSAL_ANGLE = 1e-3  # [rad] corners sharper than pi - this are cusps (stop), not blends
STRAIGHT_ANGLE = 1e-9  # [rad] corners flatter than this need no blend
MIN_LINE_LENGTH = 1e-10  # lines shorter than this (left between two blends) are dropped


class BlendedPath:
    """Lines and C2 blends through ``waypoints`` (M, dof), deviating at most ``tolerance``.

    Pieces are stored as arrays over K pieces: start parameter ``s0``, parameter ``length``,
    ``origin`` (line start or blend corner w), ``axis_x`` (line direction or y1), ``axis_y``
    (0 or y2 - y1), ``half`` (0 for lines, l for blends), ``angle`` (blend turning angle [rad]).
    """

    def __init__(self, waypoints: np.ndarray, tolerance: float) -> None:
        w = np.asarray(waypoints, dtype=float)
        self.waypoints_ = w
        self.tolerance = float(tolerance)
        dof = w.shape[1]
        seg = np.diff(w, axis=0)
        seg_len = np.linalg.norm(seg, axis=1)
        unit = seg / seg_len[:, None]
        pieces: list[tuple[np.ndarray, np.ndarray, np.ndarray, float, float, float]] = []
        cusp_after: list[bool] = []
        start = w[0].copy()
        zero = np.zeros(dof)
        for i in range(1, len(w) - 1):
            y1, y2 = unit[i - 1], unit[i]
            gap = _norm(y2 - y1)  # = 2 sin(angle / 2)
            angle = 2.0 * float(np.arcsin(min(1.0, 0.5 * gap)))
            is_cusp = angle > np.pi - REVERSAL_ANGLE
            if angle < STRAIGHT_ANGLE or is_cusp:
                pieces.append(self._line(start, w[i], zero))
                cusp_after.append(is_cusp)
                start = w[i].copy()
                continue
            ell = min(0.5 * seg_len[i - 1], 0.5 * seg_len[i], 16.0 * self.tolerance / (3.0 * gap))
            pieces.append(self._line(start, w[i] - ell * y1, zero))
            pieces.append((w[i].copy(), y1.copy(), y2 - y1, ell, 2.0 * ell, angle))
            cusp_after += [False, False]
            start = w[i] + ell * y2
        pieces.append(self._line(start, w[-1], zero))
        cusp_after.append(False)
        # a line between two blends that each took half of its segment has length ~1e-16:
        # drop it (the blends meet at the same point up to rounding)
        keep = np.array([p[4] > (0.0 if p[3] > 0.0 else MIN_LINE_LENGTH) for p in pieces])
        pieces = [p for p, k in zip(pieces, keep, strict=True) if k]
        self.origin = np.array([p[0] for p in pieces])
        self.axis_x = np.array([p[1] for p in pieces])
        self.axis_y = np.array([p[2] for p in pieces])
        self.half = np.array([p[3] for p in pieces])
        self.length = np.array([p[4] for p in pieces])
        self.angle = np.array([p[5] for p in pieces])
        self.s0 = np.concatenate([[0.0], np.cumsum(self.length)[:-1]])
        self.total_length = float(self.length.sum())
        self.cusps = (self.s0 + self.length)[np.asarray(cusp_after)[keep]]
        self._dof = dof
        self._half_or_one = np.where(self.half > 0.0, self.half, 1.0)  # finite divisor

    @staticmethod
    def _line(a: np.ndarray, b: np.ndarray, zero: np.ndarray):
        d = b - a
        n = _norm(d)
        return a.copy(), (d / n if n > 0 else zero.copy()), zero.copy(), 0.0, n, 0.0

    @property
    def dof(self) -> int:
        return self._dof

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.total_length])

    @property
    def piece_boundaries(self) -> np.ndarray:
        """Parameters where pieces start or end, (K + 1,)."""
        return np.concatenate([self.s0, [self.total_length]])

    @property
    def is_blend(self) -> np.ndarray:
        """(K,) bool: which pieces are corner blends."""
        return self.half > 0.0

    def __call__(self, path_positions: object, order: int = 0) -> np.ndarray:
        """Path derivative of ``order`` (0..3) at parameters s (...,) -> (..., dof)."""
        if order not in (0, 1, 2, 3):
            raise ValueError(f"order must be 0, 1, 2 or 3, got {order}")
        return self.derivatives(path_positions, order)[order]

    def derivatives(self, path_positions: object, max_order: int = 3) -> list[np.ndarray]:
        """[P, P', ..., P^(max_order)] at parameters s (...,), each (..., dof), in one pass."""
        if max_order not in (0, 1, 2, 3):
            raise ValueError(f"max_order must be 0, 1, 2 or 3, got {max_order}")
        s = np.asarray(path_positions, dtype=float)
        flat = np.minimum(np.maximum(s.reshape(-1), 0.0), self.total_length)
        k = np.searchsorted(self.s0, flat, side="right") - 1
        k = np.minimum(np.maximum(k, 0), len(self.s0) - 1)
        local = flat - self.s0.take(k)
        ell, div = self.half.take(k), self._half_or_one.take(k)
        # lines and blends in one pass: on a line ell = 0 and dy = 0, so the blend terms
        # vanish; its divisor is 1 there only to keep them finite
        u = np.minimum(np.maximum(local / (2.0 * div), 0.0), 1.0)
        phi = ell * u**3 * (2.0 - u)
        slope = u**2 * (3.0 - 2.0 * u)
        bend = 3.0 * u * (1.0 - u) / div
        twist = 1.5 * (1.0 - 2.0 * u) / div**2
        out = np.empty((max_order + 1, flat.size, self._dof))
        _derivatives_kernel(k, local, ell, phi, slope, bend, twist, self.origin, self.axis_x,
                            self.axis_y, out)
        return [o.reshape((*s.shape, self._dof)) for o in out]


@numba.njit(cache=True)
def _derivatives_kernel(k: np.ndarray, local: np.ndarray, ell: np.ndarray, phi: np.ndarray,
                        slope: np.ndarray, bend: np.ndarray, twist: np.ndarray,
                        origin: np.ndarray, axis_x: np.ndarray, axis_y: np.ndarray,
                        out: np.ndarray) -> None:
    """out[order, i] = the path derivative of that order at point i (on piece k[i]), orders
    0 .. len(out) - 1, from the point's scalars: a blend is w + (local - l) y1 + phi dy (the
    line formula minus l y1 plus phi dy), its first derivative y1 + slope dy, its second
    bend dy, its third twist dy. One pass without (N, dof) gathers."""
    n_orders, dof = out.shape[0], out.shape[2]
    for i in range(k.size):
        p = k[i]
        for j in range(dof):
            x, dy = axis_x[p, j], axis_y[p, j]
            out[0, i, j] = (origin[p, j] + local[i] * x) + (phi[i] * dy - ell[i] * x)
            if n_orders > 1:
                out[1, i, j] = x + slope[i] * dy
            if n_orders > 2:
                out[2, i, j] = bend[i] * dy
            if n_orders > 3:
                out[3, i, j] = twist[i] * dy


def _norm(v: np.ndarray) -> float:
    """Euclidean norm of a 1-D vector: what ``np.linalg.norm`` computes, without its overhead."""
    return math.sqrt(float(v.dot(v)))
