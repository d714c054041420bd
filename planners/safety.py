"""``SafetyFilter``: the scripted policy's last check of an action, and its evasive fallback.

The env's servo (velocity ramps within the acceleration limits, braking before the joint
limits) is rolled out exactly (``redarm_gym.envs.servo.servo_rollout`` with the env's
``physics_substeps``) for candidate actions, and the checker predicts the arm's clearance
along each rollout against the obstacles' predicted motion.

- ``worst_clearance``: the worst predicted clearance [m] of each candidate action, held for
  some control periods and then braking.
- ``fallback``: an evasive action. Holding still when holding keeps ``comfortable_clearance``
  over the escape horizon; otherwise the candidate (hold, reversal, unit joint moves,
  clearance ascent, random) whose rollout, held for ``escape_steps`` periods then braking,
  keeps the largest predicted clearance among those safe (``min_clearance``) over the next
  period and braking (``safety_steps``).

``PlanFollower`` uses it on every control step (``planners.follower``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from redarm_gym.envs.servo import servo_rollout as env_servo_rollout


def servo_rollout(q: np.ndarray, qd: np.ndarray, v_first: np.ndarray, dt: float,
                  n_sub: int, n_brake: int, lower: np.ndarray, upper: np.ndarray,
                  max_acceleration: np.ndarray, n_first: int = 1) -> np.ndarray:
    """Positions (n, n_sub (n_first + n_brake), 6) of the env's servo law for n commands.

    The first ``n_first`` control periods (``dt`` [s], ``n_sub`` substeps each) command the
    velocity ``v_first`` (n, 6), the next ``n_brake`` periods command zero velocity (braking).
    The motion law is the env's own (``redarm_gym.envs.servo.servo_rollout``), so the
    prediction is exactly what ``AvoidEnv.step`` will do, braking before the joint limits
    included.
    """
    v_first = np.asarray(v_first, dtype=np.float64)
    v_cmd = np.zeros((len(v_first), n_sub * (n_first + n_brake), 6))
    v_cmd[:, : n_sub * n_first] = v_first[:, None, :]
    positions, _ = env_servo_rollout(q, qd, v_cmd, dt / n_sub, lower, upper, max_acceleration)
    return positions


class SafetyFilter:
    """Predicted-clearance check of actions and the evasive fallback (see module docstring).

    ``min_clearance`` [m]: the least predicted clearance an action may keep over the next
    period (and braking); ``safety_steps``: braking periods after it; ``n_candidates``: random
    evasive candidates; ``escape_steps``: periods an evasive candidate is held in its longer
    rollout; ``comfortable_clearance`` [m]: holding still wins when it keeps this much.
    """

    def __init__(self, min_clearance: float = 0.03, safety_steps: int = 4,
                 n_candidates: int = 24, escape_steps: int = 20,
                 comfortable_clearance: float = 0.3) -> None:
        self.min_clearance = float(min_clearance)
        self.safety_steps = int(safety_steps)
        self.n_candidates = int(n_candidates)
        self.escape_steps = int(escape_steps)
        self.comfortable_clearance = float(comfortable_clearance)

    def worst_clearance(self, u: Any, q: np.ndarray, actions: np.ndarray, t: float,
                        n_first: int = 1, n_brake: int | None = None) -> np.ndarray:
        """Worst predicted clearance [m] of each action (n, 6) in the env ``u`` at time t [s]:
        held ``n_first`` periods (a constant position increment is a constant velocity), then
        braking ``n_brake`` (default ``safety_steps``)."""
        arm, dt = u.arm, float(u.control_dt)
        n_brake = self.safety_steps if n_brake is None else n_brake
        targets = np.clip(q + actions * arm.max_velocity * dt, arm.lower, arm.upper)
        v_cmd = (targets - q) / dt
        n_sub = int(u.physics_substeps)  # the env's substeps: the rollout is its exact law
        qs = servo_rollout(q, np.asarray(u.qd, dtype=np.float64), v_cmd, dt, n_sub,
                           n_brake, arm.lower, arm.upper, arm.max_acceleration, n_first)
        n, m = qs.shape[:2]
        times = t + dt / n_sub * np.arange(1, m + 1)
        clear = u.checker.clearance(qs.reshape(-1, 6), u.obstacles, times=np.tile(times, n))
        return clear.reshape(n, m).min(axis=1)

    def is_safe(self, u: Any, q: np.ndarray, action: np.ndarray, t: float) -> bool:
        """Whether the servo's motion for ``action`` (6,) over the next period keeps
        ``min_clearance`` (no braking periods: a plan's next step)."""
        return not self.worst_clearance(u, q, action[None], t, n_brake=0)[0] < self.min_clearance

    def fallback(self, u: Any, q: np.ndarray, t: float, last_action: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
        """An evasive action (6,): the candidate whose longer rollout keeps the most clearance.

        Candidates: hold, reversal of ``last_action``, unit moves of each joint, the direction
        of steepest clearance increase (finite differences) and random actions (from
        ``rng``), at full and half amplitude. Each is rolled out held for ``escape_steps``
        periods and then braking; among those that are safe over the next period and
        braking, the largest worst-case clearance wins.
        """
        dt = float(u.control_dt)
        h = 1e-3 * u.arm.max_velocity
        probe = np.clip(q + np.vstack([np.diag(h), -np.diag(h)]), u.arm.lower, u.arm.upper)
        c = u.checker.clearance(probe, u.obstacles, times=t + dt)
        grad = (c[:6] - c[6:]) / (2 * h) * u.arm.max_velocity
        norm = np.max(np.abs(grad))
        ascent = grad / norm if norm > 0 else np.zeros(6)
        base = np.vstack([-last_action, np.eye(6), -np.eye(6), ascent,
                          rng.uniform(-1.0, 1.0, (self.n_candidates, 6))])
        candidates = np.vstack([np.zeros(6), base, 0.5 * base])
        short = self.worst_clearance(u, q, candidates, t)
        long = self.worst_clearance(u, q, candidates, t, n_first=self.escape_steps)
        score = np.where(short >= self.min_clearance, np.minimum(short, long), -np.inf)
        if not np.any(np.isfinite(score)):
            score = short
        if score[0] >= self.comfortable_clearance:
            return candidates[0]  # holding still is safe enough: wait for a plan
        return candidates[int(np.argmax(score))]
