"""Motion times of a planned path: the quantity the paper's Eq. (16) describes (erratum 8)."""

from __future__ import annotations

import numpy as np


def rest_to_rest_time(distance: np.ndarray, v_max: float, a_max: float) -> np.ndarray:
    """Minimum time [s] of a 1-D rest-to-rest move of ``distance`` (>= 0) under |v|, |a| limits."""
    d = np.asarray(distance, dtype=np.float64)
    cruise = d >= v_max**2 / a_max  # the trapezoid reaches top speed
    return np.where(cruise, d / v_max + v_max / a_max, 2.0 * np.sqrt(d / a_max))


def joint_motion_times(waypoints: np.ndarray, max_velocity: np.ndarray,
                       max_acceleration: np.ndarray) -> np.ndarray:
    """Per joint, the time-optimal time [s] to follow its own planned values alone, (6,).

    A joint must stop where it reverses, so its path splits into monotone runs; each run is a
    rest-to-rest trapezoid (or triangle). This is h_i / (sigma_i v) of Eq. (16) made exact:
    h_i the joint's travel, v its speed limit, plus the time lost to accelerating.
    """
    w = np.asarray(waypoints, dtype=np.float64)
    times = np.zeros(w.shape[1])
    for j in range(w.shape[1]):
        steps = np.diff(w[:, j])
        steps = steps[steps != 0.0]
        if steps.size == 0:
            continue
        reversal = np.flatnonzero(np.diff(np.sign(steps)) != 0) + 1
        runs = np.split(np.abs(steps), reversal)
        lengths = np.array([r.sum() for r in runs])
        times[j] = float(np.sum(rest_to_rest_time(lengths, max_velocity[j],
                                                  max_acceleration[j])))
    return times


def eq16_rows(per_joint: np.ndarray) -> np.ndarray:
    """Eq. (16): T_N = (1/N) sum_{i<=N} t_i for N = 1..6 (the paper's Table 2 rows), (..., 6)."""
    t = np.asarray(per_joint, dtype=np.float64)
    return np.cumsum(t, axis=-1) / np.arange(1, t.shape[-1] + 1)
