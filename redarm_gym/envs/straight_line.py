"""The naive reference motion: the straight joint-space line from start to goal at full speed.

The path q(s) = q_start + s (q_goal - q_start), s in [0, 1], is timed by the fastest trapezoidal
profile s(t) that keeps every joint within its velocity and acceleration limits:
ds/dt <= min_i vmax_i / |dq_i| and d2s/dt2 <= min_i amax_i / |dq_i|. Scenario generation puts
obstacles where this motion passes, and ``StraightLinePolicy`` executes it in the env, which is
how the env's naive-collision rate is measured.
"""

from __future__ import annotations

import itertools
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


class PiecewiseLinearMotion:
    """Rest-to-rest ``StraightLineMotion`` segments through ``waypoints`` (K, 6), one by one."""

    def __init__(self, waypoints: np.ndarray, max_velocity: np.ndarray,
                 max_acceleration: np.ndarray) -> None:
        wp = np.asarray(waypoints, dtype=np.float64)
        if wp.ndim != 2 or wp.shape[1] != 6 or len(wp) < 1 or not np.all(np.isfinite(wp)):
            raise ValueError(f"waypoints must be a finite (K >= 1, 6) array, got {wp.shape}")
        self.waypoints = wp.copy()
        self.segments = [StraightLineMotion(a, b, max_velocity, max_acceleration)
                         for a, b in itertools.pairwise(wp)]
        self.starts = np.concatenate([[0.0], np.cumsum([m.duration for m in self.segments])])
        self.duration = float(self.starts[-1])

    def position(self, t: float) -> np.ndarray:
        """q(t) [rad|m] for one time t [s] (the last waypoint after ``duration``)."""
        if not self.segments or t >= self.duration:
            return self.waypoints[-1].copy()
        k = int(np.searchsorted(self.starts, t, side="right")) - 1
        k = min(max(k, 0), len(self.segments) - 1)
        return self.segments[k].position(t - self.starts[k])


class PathFollowerPolicy:
    """Drives an ``AvoidEnv`` along ``PiecewiseLinearMotion`` through ``waypoints``.

    The reference is timed with ``accel_scale`` x the acceleration limits (headroom for the
    servo to catch up); each step commands the reference's mean velocity over the next control
    period plus ``gain`` [1/s] x the position error. Works in both control modes.
    ``waypoints=None`` is the straight line from the env's start to its ``q_goal``, re-planned
    at every new episode (when the env's ``sim_time`` goes back). ``predict`` follows SB3.
    """

    def __init__(self, env: object, waypoints: np.ndarray | None = None,
                 accel_scale: float = 0.7, gain: float = 5.0) -> None:
        if not 0.0 < accel_scale <= 1.0:
            raise ValueError(f"accel_scale must be in (0, 1], got {accel_scale!r}")
        if not gain >= 0.0:
            raise ValueError(f"gain must be >= 0 [1/s], got {gain!r}")
        self.env = env.unwrapped  # type: ignore[attr-defined]
        self.waypoints = None if waypoints is None else np.asarray(waypoints, dtype=np.float64)
        self.accel_scale = float(accel_scale)
        self.gain = float(gain)
        self._motion: PiecewiseLinearMotion | None = None
        self._t0 = 0.0
        self._last_time = -1.0

    def reset(self) -> None:
        """Plan the reference from the env's current state (done automatically per episode)."""
        u = self.env
        wp = np.stack([u.q, u.q_goal]) if self.waypoints is None else self.waypoints
        self._motion = PiecewiseLinearMotion(wp, u.arm.max_velocity,
                                             self.accel_scale * u.arm.max_acceleration)
        self._t0 = u.sim_time

    @property
    def motion(self) -> PiecewiseLinearMotion | None:
        """The current reference motion (None before the first ``predict``/``reset``)."""
        return self._motion

    def predict(self, observation: object = None, state: object = None,
                episode_start: object = None, deterministic: bool = True
                ) -> tuple[np.ndarray, None]:
        """The action in [-1, 1]^6 for the env's current state."""
        u = self.env
        if self._motion is None or u.sim_time <= self._last_time:
            self.reset()
        self._last_time = u.sim_time
        t = u.sim_time - self._t0
        q_now, q_next = self._motion.position(t), self._motion.position(t + u.control_dt)
        v = (q_next - q_now) / u.control_dt + self.gain * (q_now - u.q)
        return np.clip(v / u.arm.max_velocity, -1.0, 1.0).astype(np.float32), None


class StraightLinePolicy(PathFollowerPolicy):
    """The naive policy: the straight joint-space line start -> ``q_goal`` at full speed and
    full acceleration (the timing scenario generation assumes)."""

    def __init__(self, env: object, gain: float = 5.0) -> None:
        super().__init__(env, None, accel_scale=1.0, gain=gain)
