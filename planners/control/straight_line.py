"""Scripted reference motions executed in the env: a waypoint path or the naive straight line.

``PathFollowerPolicy`` follows rest-to-rest straight joint-space segments through waypoints
(``PiecewiseLinearMotion``, each segment a ``redarm_gym.envs.straight_line.StraightLineMotion``);
``StraightLinePolicy`` is the naive motion start -> goal at full speed, the one scenario
generation times its obstacles against. Both read the live env (``env.unwrapped``: q,
sim_time, q_goal) and ignore the obstacles.
"""

from __future__ import annotations

import itertools

import numpy as np

from redarm_gym.envs.servo import action_for_target
from redarm_gym.envs.straight_line import StraightLineMotion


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
        action = action_for_target(u.q + v * u.control_dt, u.q, u.control_dt,
                                   u.arm.max_velocity)
        return action.astype(np.float32), None


class StraightLinePolicy(PathFollowerPolicy):
    """The naive policy: the straight joint-space line start -> ``q_goal`` at full speed and
    full acceleration (the timing scenario generation assumes)."""

    def __init__(self, env: object, gain: float = 5.0) -> None:
        super().__init__(env, None, accel_scale=1.0, gain=gain)
