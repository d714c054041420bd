"""Drawing on rendered frames (uint8 RGB arrays): polylines, rings and discs in pixel space.

Pixel coordinates are (column, row) floats as returned by ``AvoidEnv.project_to_frame``;
NaN points are skipped. Everything draws in place and clips at the frame's border.
"""

from __future__ import annotations

import itertools

import numpy as np

Color = tuple[int, int, int]


def _stamp(frame: np.ndarray, cols: np.ndarray, rows: np.ndarray, color: Color,
           half_width: int) -> None:
    h, w = frame.shape[:2]
    ok = np.isfinite(cols) & np.isfinite(rows)
    c, r = np.rint(cols[ok]).astype(int), np.rint(rows[ok]).astype(int)
    for dc in range(-half_width, half_width + 1):
        for dr in range(-half_width, half_width + 1):
            cc, rr = c + dc, r + dr
            inside = (cc >= 0) & (cc < w) & (rr >= 0) & (rr < h)
            frame[rr[inside], cc[inside]] = color


def draw_polyline(frame: np.ndarray, points_px: np.ndarray, color: Color,
                  half_width: int = 1) -> None:
    """Connect consecutive pixel points (N, 2) with lines of ``2 half_width + 1`` pixels."""
    pts = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
    for a, b in itertools.pairwise(pts):
        if not (np.isfinite(a).all() and np.isfinite(b).all()):
            continue
        n = max(int(np.ceil(np.abs(b - a).max())), 1) + 1
        s = np.linspace(0.0, 1.0, n)[:, None]
        seg = a + s * (b - a)
        _stamp(frame, seg[:, 0], seg[:, 1], color, half_width)
    if len(pts) == 1:
        _stamp(frame, pts[:, 0], pts[:, 1], color, half_width)


def draw_ring(frame: np.ndarray, center_px: np.ndarray, radius_px: float, color: Color,
              half_width: int = 1) -> None:
    """A circle outline of ``radius_px`` pixels around ``center_px`` (2,)."""
    c = np.asarray(center_px, dtype=np.float64).reshape(2)
    if not (np.isfinite(c).all() and np.isfinite(radius_px)) or radius_px <= 0:
        return
    n = max(int(2 * np.pi * radius_px), 8) + 1
    a = np.linspace(0.0, 2 * np.pi, n)
    draw_polyline(frame, np.c_[c[0] + radius_px * np.cos(a), c[1] + radius_px * np.sin(a)],
                  color, half_width)


def blend_disc(frame: np.ndarray, center_px: np.ndarray, radius_px: float, color: Color,
               alpha: float = 0.3) -> None:
    """A filled disc mixed into the frame with opacity ``alpha`` in [0, 1]."""
    c = np.asarray(center_px, dtype=np.float64).reshape(2)
    if not (np.isfinite(c).all() and np.isfinite(radius_px)) or radius_px <= 0:
        return
    h, w = frame.shape[:2]
    r0, r1 = max(int(c[1] - radius_px), 0), min(int(c[1] + radius_px) + 1, h)
    c0, c1 = max(int(c[0] - radius_px), 0), min(int(c[0] + radius_px) + 1, w)
    if r0 >= r1 or c0 >= c1:
        return
    rr, cc = np.mgrid[r0:r1, c0:c1]
    inside = (rr - c[1]) ** 2 + (cc - c[0]) ** 2 <= radius_px**2
    patch = frame[r0:r1, c0:c1].astype(np.float64)
    patch[inside] = (1 - alpha) * patch[inside] + alpha * np.asarray(color, dtype=np.float64)
    frame[r0:r1, c0:c1] = np.rint(patch).astype(np.uint8)


def sphere_radius_px(project, center: np.ndarray, radius: float) -> float:
    """Apparent radius [px] of a sphere of ``radius`` [m] at ``center`` (3,): the largest pixel
    distance from the projected centre to the projections of six points on its surface;
    ``project`` maps world points (N, 3) to pixels (N, 2)."""
    c = np.asarray(center, dtype=np.float64).reshape(3)
    pts = np.vstack([c, c + radius * np.vstack([np.eye(3), -np.eye(3)])])
    px = project(pts)
    d = np.linalg.norm(px[1:] - px[0], axis=1)
    return float(np.nanmax(d)) if np.isfinite(d).any() else float("nan")
