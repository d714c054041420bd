"""The naive reference motion: the straight joint-space line from start to goal at full speed.

The path q(s) = q_start + s (q_goal - q_start), s in [0, 1], is timed by the fastest trapezoidal
profile s(t) that keeps every joint within its velocity and acceleration limits:
ds/dt <= min_i vmax_i / |dq_i| and d2s/dt2 <= min_i amax_i / |dq_i|. Scenario generation puts
obstacles where this motion passes; ``planners.control.StraightLinePolicy`` executes it in the
env, which is how the env's naive-collision rate is measured.
"""

from __future__ import annotations

import math

import numpy as np


class StraightLineMotion:
    """Time-optimal straight joint-space motion ``q_start -> q_goal`` under per-joint limits."""

    def __init__(self, q_start: np.ndarray, q_goal: np.ndarray, max_velocity: np.ndarray,
                 max_acceleration: np.ndarray) -> None:
        self.q_start = np.array(q_start, dtype=np.float64)  # a copy: callers mutate theirs
        self.delta = np.asarray(q_goal, dtype=np.float64) - self.q_start
        mag = np.abs(self.delta)
        moving = mag > 1e-12
        if not np.any(moving):
            self.s_velocity = self.s_acceleration = math.inf
            self.t_accel = self.duration = 0.0
            return
        v = float(np.min(np.asarray(max_velocity)[moving] / mag[moving]))
        a = float(np.min(np.asarray(max_acceleration)[moving] / mag[moving]))
        if v * v / a >= 1.0:  # triangular profile: never reaches full speed
            self.t_accel = math.sqrt(1.0 / a)
            v = a * self.t_accel
            self.duration = 2.0 * self.t_accel
        else:
            self.t_accel = v / a
            self.duration = self.t_accel + 1.0 / v
        self.s_velocity, self.s_acceleration = v, a

    def s_at(self, t: object) -> np.ndarray:
        """Path parameter s(t) in [0, 1] for times t (...,) [s]."""
        t = np.clip(np.asarray(t, dtype=np.float64), 0.0, self.duration)
        if self.duration == 0.0:
            return np.ones_like(t)
        a, v, ta, T = self.s_acceleration, self.s_velocity, self.t_accel, self.duration
        rise = 0.5 * a * t**2
        cruise = 0.5 * a * ta**2 + v * (t - ta)
        fall = 1.0 - 0.5 * a * (T - t) ** 2
        return np.where(t < ta, rise, np.where(t <= T - ta, cruise, fall))

    def position(self, t: object) -> np.ndarray:
        """q(t) [rad|m], (...,) -> (..., 6)."""
        return self.q_start + self.s_at(t)[..., None] * self.delta
