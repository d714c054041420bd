"""Signed distances between primitives: compiled scalar kernels and batched numpy-facing wrappers.

All distances are in metres; negative means penetration. Kinds that occur in the checker:

- capsule-capsule: |closest points of the two segments| - r_a - r_b (exact while the segments
  do not cross; when they cross it gives -(r_a + r_b), a penetration estimate);
- capsule-sphere: |segment-point distance| - r_c - r_s (exact, same remark);
- capsule-box: min over the segment of the box's signed distance function, minus r_c, in closed
  form in the box frame. Outside the box the squared distance along the segment is a convex
  piecewise quadratic in the segment parameter s whose pieces end where the segment crosses a
  slab face; each piece is minimised exactly (exact distance). When the segment meets the box,
  the value is minus the depth of the deepest segment point below the box surface (min of a
  max of six linear functions, solved at their crossings), an estimate of the capsule's
  penetration depth;
- capsule-floor: min(z_0, z_1) - r (exact, the floor is the half-space z <= 0).
"""

from __future__ import annotations

import math

import numba
import numpy as np

_EPS = 1e-14


@numba.njit(cache=True, inline="always")
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@numba.njit(cache=True, inline="always")
def segment_segment_distance(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray,
                             b1: np.ndarray) -> float:
    """Distance [m] between segments a0-a1 and b0-b1 (each (3,)); Ericson, RTCD 5.1.9."""
    d1x, d1y, d1z = a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]
    d2x, d2y, d2z = b1[0] - b0[0], b1[1] - b0[1], b1[2] - b0[2]
    rx, ry, rz = a0[0] - b0[0], a0[1] - b0[1], a0[2] - b0[2]
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    if a <= _EPS and e <= _EPS:
        s = 0.0
        t = 0.0
    elif a <= _EPS:
        s = 0.0
        t = _clamp01(f / e)
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= _EPS:
            t = 0.0
            s = _clamp01(-c / a)
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            denom = a * e - b * b
            s = _clamp01((b * f - c * e) / denom) if denom > _EPS * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((b - c) / a)
    dx = rx + d1x * s - d2x * t
    dy = ry + d1y * s - d2y * t
    dz = rz + d1z * s - d2z * t
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True, inline="always")
def segment_point_distance(a0: np.ndarray, a1: np.ndarray, p: np.ndarray) -> float:
    """Distance [m] between segment a0-a1 and point p (each (3,))."""
    dx, dy, dz = a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]
    rx, ry, rz = p[0] - a0[0], p[1] - a0[1], p[2] - a0[2]
    dd = dx * dx + dy * dy + dz * dz
    s = _clamp01((rx * dx + ry * dy + rz * dz) / dd) if dd > _EPS else 0.0
    ex, ey, ez = rx - s * dx, ry - s * dy, rz - s * dz
    return math.sqrt(ex * ex + ey * ey + ez * ez)


@numba.njit(cache=True, inline="always")
def _box_sdf(x: float, y: float, z: float, hx: float, hy: float, hz: float) -> float:
    """Signed distance [m] of a box-frame point to the box with half extents h (centred)."""
    qx = abs(x) - hx
    qy = abs(y) - hy
    qz = abs(z) - hz
    ox = qx if qx > 0.0 else 0.0
    oy = qy if qy > 0.0 else 0.0
    oz = qz if qz > 0.0 else 0.0
    inside = max(qx, max(qy, qz))
    return math.sqrt(ox * ox + oy * oy + oz * oz) + (inside if inside < 0.0 else 0.0)


@numba.njit(cache=True, inline="always")
def _segment_hits_box(px: float, py: float, pz: float, dx: float, dy: float, dz: float,
                      hx: float, hy: float, hz: float) -> bool:
    """Slab test: does the box-frame segment p + s d, s in [0, 1], meet the box [-h, h]?"""
    lo, hi = 0.0, 1.0
    for p, d, h in ((px, dx, hx), (py, dy, hy), (pz, dz, hz)):
        if abs(d) < _EPS:
            if abs(p) > h:
                return False
        else:
            t0 = (-h - p) / d
            t1 = (h - p) / d
            if t0 > t1:
                t0, t1 = t1, t0
            lo = max(lo, t0)
            hi = min(hi, t1)
            if lo > hi:
                return False
    return True


@numba.njit(cache=True, inline="always")
def _piece_min(ta: float, tb: float, px: float, py: float, pz: float, dx: float, dy: float,
               dz: float, hx: float, hy: float, hz: float) -> float:
    """Min over s in [ta, tb] of the squared distance of p + s d to the box, on a piece where
    the set of axes outside the slab |x_i| <= h_i (and their side) does not change."""
    sm = 0.5 * (ta + tb)
    a = 0.0
    b = 0.0
    c = 0.0
    for p, d, h in ((px, dx, hx), (py, dy, hy), (pz, dz, hz)):
        v = p + sm * d
        if v > h:
            off = p - h
        elif v < -h:
            off = p + h
        else:
            continue
        a += d * d
        b += off * d
        c += off * off
    s = ta
    if a > _EPS:
        s = min(max(-b / a, ta), tb)
    return max(a * s * s + 2.0 * b * s + c, 0.0)


@numba.njit(cache=True, inline="always")
def _deepest(px: float, py: float, pz: float, dx: float, dy: float, dz: float, hx: float,
             hy: float, hz: float) -> float:
    """Min over s in [0, 1] of max_i (|p_i + s d_i| - h_i): convex, piecewise linear, so the
    minimum is at s = 0, s = 1 or where two of the six lines +-(p_i + s d_i) - h_i cross."""
    best = min(_box_sdf(px, py, pz, hx, hy, hz), _box_sdf(px + dx, py + dy, pz + dz, hx, hy, hz))
    offs = (px - hx, -px - hx, py - hy, -py - hy, pz - hz, -pz - hz)
    slopes = (dx, -dx, dy, -dy, dz, -dz)
    for i in range(6):
        for j in range(i + 1, 6):
            ds = slopes[i] - slopes[j]
            if abs(ds) < _EPS:
                continue
            s = (offs[j] - offs[i]) / ds
            if 0.0 < s < 1.0:
                best = min(best, _box_sdf(px + s * dx, py + s * dy, pz + s * dz, hx, hy, hz))
    return best


@numba.njit(cache=True, inline="always")
def segment_box_signed_distance(a0: np.ndarray, a1: np.ndarray, center: np.ndarray,
                                rotation: np.ndarray, half: np.ndarray,
                                stop_below: float, skip_above: float = np.inf) -> float:
    """Min over the segment a0-a1 of the box's signed distance [m] (see module docstring).

    ``rotation`` (3, 3) maps box-frame vectors to the world frame. Shortcuts, which never change
    a comparison against the two thresholds: returns a lower bound >= ``skip_above`` when the
    minimum cannot be below ``skip_above``, and some value < ``stop_below`` (> 0) when the
    segment meets the box. The defaults (-inf, inf) give the exact minimum.
    """
    ux, uy, uz = a0[0] - center[0], a0[1] - center[1], a0[2] - center[2]
    vx, vy, vz = a1[0] - center[0], a1[1] - center[1], a1[2] - center[2]
    # into the box frame: R^T (p - c)
    px = rotation[0, 0] * ux + rotation[1, 0] * uy + rotation[2, 0] * uz
    py = rotation[0, 1] * ux + rotation[1, 1] * uy + rotation[2, 1] * uz
    pz = rotation[0, 2] * ux + rotation[1, 2] * uy + rotation[2, 2] * uz
    qx = rotation[0, 0] * vx + rotation[1, 0] * vy + rotation[2, 0] * vz
    qy = rotation[0, 1] * vx + rotation[1, 1] * vy + rotation[2, 1] * vz
    qz = rotation[0, 2] * vx + rotation[1, 2] * vy + rotation[2, 2] * vz
    hx, hy, hz = half[0], half[1], half[2]
    dx, dy, dz = qx - px, qy - py, qz - pz
    # lower bound: distance from the segment's box-frame AABB to the box
    gx = max(min(px, qx) - hx, -hx - max(px, qx), 0.0)
    gy = max(min(py, qy) - hy, -hy - max(py, qy), 0.0)
    gz = max(min(pz, qz) - hz, -hz - max(pz, qz), 0.0)
    bound = math.sqrt(gx * gx + gy * gy + gz * gz)
    if bound >= skip_above and bound > 0.0:
        return bound
    if _segment_hits_box(px, py, pz, dx, dy, dz, hx, hy, hz):
        if stop_below > 0.0:
            return 0.0
        return _deepest(px, py, pz, dx, dy, dz, hx, hy, hz)
    # outside: the squared distance is convex and piecewise quadratic in s, with its pieces
    # separated by the (at most 6) parameters where the segment crosses a slab face
    cuts = (
        (hx - px) / dx if abs(dx) > _EPS else 2.0, (-hx - px) / dx if abs(dx) > _EPS else 2.0,
        (hy - py) / dy if abs(dy) > _EPS else 2.0, (-hy - py) / dy if abs(dy) > _EPS else 2.0,
        (hz - pz) / dz if abs(dz) > _EPS else 2.0, (-hz - pz) / dz if abs(dz) > _EPS else 2.0,
    )
    best = np.inf
    ta = 0.0
    while ta < 1.0:  # walk the pieces left to right: next cut above ta, or 1
        tb = 1.0
        for t in cuts:
            if ta < t < tb:
                tb = t
        best = min(best, _piece_min(ta, tb, px, py, pz, dx, dy, dz, hx, hy, hz))
        ta = tb
    return math.sqrt(best)


@numba.njit(cache=True)
def _capsule_box_batch(a0, a1, r, center, rotation, half, out):  # pragma: no cover - compiled
    for k in range(a0.shape[0]):
        out[k] = segment_box_signed_distance(a0[k], a1[k], center[k], rotation[k], half[k],
                                             -np.inf) - r[k]


@numba.njit(cache=True)
def _capsule_capsule_batch(a0, a1, ra, b0, b1, rb, out):  # pragma: no cover - compiled
    for k in range(a0.shape[0]):
        out[k] = segment_segment_distance(a0[k], a1[k], b0[k], b1[k]) - ra[k] - rb[k]


@numba.njit(cache=True)
def _capsule_sphere_batch(a0, a1, r, c, rs, out):  # pragma: no cover - compiled
    for k in range(a0.shape[0]):
        out[k] = segment_point_distance(a0[k], a1[k], c[k]) - r[k] - rs[k]


def _broadcast(*arrays: object, trailing: tuple[tuple[int, ...], ...]) -> list[np.ndarray]:
    arrs = [np.asarray(a, dtype=np.float64) for a in arrays]
    batch = np.broadcast_shapes(*(a.shape[: a.ndim - len(t)] for a, t in zip(arrs, trailing,
                                                                            strict=True)))
    return [np.ascontiguousarray(np.broadcast_to(a, (*batch, *t)).reshape(-1, *t))
            for a, t in zip(arrs, trailing, strict=True)] + [batch]


def capsule_capsule(a0: object, a1: object, ra: object, b0: object, b1: object,
                    rb: object) -> np.ndarray:
    """Signed distance [m] of capsules (a0-a1, ra) and (b0-b1, rb); points (..., 3)."""
    *arrs, batch = _broadcast(a0, a1, ra, b0, b1, rb,
                              trailing=((3,), (3,), (), (3,), (3,), ()))
    out = np.empty(arrs[0].shape[0])
    _capsule_capsule_batch(arrs[0], arrs[1], arrs[2].ravel(), arrs[3], arrs[4], arrs[5].ravel(),
                           out)
    return out.reshape(batch)


def capsule_sphere(a0: object, a1: object, r: object, center: object,
                   radius: object) -> np.ndarray:
    """Signed distance [m] of the capsule (a0-a1, r) and the sphere (center, radius)."""
    *arrs, batch = _broadcast(a0, a1, r, center, radius, trailing=((3,), (3,), (), (3,), ()))
    out = np.empty(arrs[0].shape[0])
    _capsule_sphere_batch(arrs[0], arrs[1], arrs[2].ravel(), arrs[3], arrs[4].ravel(), out)
    return out.reshape(batch)


def capsule_box(a0: object, a1: object, r: object, center: object, rotation: object,
                half_extents: object) -> np.ndarray:
    """Signed distance [m] of the capsule (a0-a1, r) and the oriented box (see module doc)."""
    *arrs, batch = _broadcast(a0, a1, r, center, rotation, half_extents,
                              trailing=((3,), (3,), (), (3,), (3, 3), (3,)))
    out = np.empty(arrs[0].shape[0])
    _capsule_box_batch(arrs[0], arrs[1], arrs[2].ravel(), arrs[3], arrs[4], arrs[5], out)
    return out.reshape(batch)
