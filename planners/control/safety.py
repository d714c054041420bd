"""``SafetyFilter``: the last check of each action, and the evasive fallback.

The env's servo (``redarm_gym.envs.servo``: the action read by ``command_velocity``, velocity
ramps within the acceleration limits, braking before the joint limits) is rolled out with the
env's ``physics_substeps`` for candidate actions, and the checker predicts the arm's clearance
along each rollout against the obstacles of the ``WorldState`` (at the times of the rollout).

- ``worst_clearance``: the worst predicted clearance [m] of each candidate action, held for
  some control periods and then braking.
- ``is_safe``: whether an action keeps ``min_clearance`` over the next period.
- ``fallback``: an evasive action. Holding still when holding keeps ``comfortable_clearance``
  over the escape horizon; otherwise the candidate (hold, reversal, unit joint moves,
  clearance ascent, random) whose rollout, held for ``escape_steps`` periods then braking,
  keeps the largest predicted clearance among those safe (``min_clearance``) over the next
  period and braking (``safety_steps``); when none is, the one whose held rollout keeps the
  most clearance from the obstacles moving on as observed (an escape from where they head).

The prediction is as good as the obstacles' predicted motion: with the oracle's motion models
(``privileged_state``) it is the env's own future up to the checker's exactness.
"""

from __future__ import annotations

import numpy as np

from planners.control.config import SafetyConfig
from planners.control.world import ControlSetup, WorldState
from redarm_gym.envs.servo import command_velocity, servo_rollout

_CEILING_SLACK = 1e-9  # [m] above the threshold a ceiling of the obstacles' query keeps


def hold_then_brake(setup: ControlSetup, q: np.ndarray, qd: np.ndarray, v_first: np.ndarray,
                    n_first: int = 1, n_brake: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (n, physics_substeps (n_first + n_brake), 6) of the env's servo
    for n commands, after each substep.

    The first ``n_first`` control periods command the velocity ``v_first`` (n, 6) [rad/s|m/s],
    the next ``n_brake`` periods zero velocity (braking). The law is the env's own
    (``servo_rollout``, with the env's substeps), joint-limit braking included.
    """
    n_sub, dt = setup.physics_substeps, setup.control_dt
    v_first = np.asarray(v_first, dtype=np.float64)
    v_cmd = np.zeros((len(v_first), n_sub * (n_first + n_brake), 6))
    v_cmd[:, : n_sub * n_first] = v_first[:, None, :]
    arm = setup.arm
    return servo_rollout(q, qd, v_cmd, dt / n_sub, arm.lower, arm.upper, arm.max_acceleration)


def rollout_clearances(setup: ControlSetup, state: WorldState, qs: np.ndarray, qds: np.ndarray,
                       between_substeps: bool, stride: int = 1, below: float | None = None
                       ) -> np.ndarray:
    """Predicted clearance [m] (n, m // stride) of each servo rollout from ``state`` after
    every ``stride``-th of its m substeps: positions and velocities (n, m, 6)
    (``hold_then_brake``) checked against ``state.obstacles`` at those substep instants.

    ``between_substeps``: each sample's clearance is reduced by how far any point of the arm
    can travel within the ``stride`` substeps before it (``checker.edge_bound`` times the
    largest servo speed over them: servo speeds are linear within a substep, so the largest is
    at a substep's end), so the bound holds for the arm at every instant, not only at the
    samples. With ``stride`` > 1 the obstacles are still taken at the sample instants only (a
    score, not a check). ``below`` [m], optional, for a caller that only compares the values
    with ``below``: values at or above it may come back as any value at or above it (the
    obstacles' query skips what cannot bring them below).
    """
    n, m = qs.shape[:2]
    if stride < 1 or m % stride:
        raise ValueError(f"stride {stride} does not divide the rollout's {m} substeps")
    dt_sub = setup.control_dt / setup.physics_substeps
    picked = np.arange(stride - 1, m, stride)
    times = state.time + dt_sub * (picked + 1)
    travel = 0.0
    if between_substeps:
        before = np.concatenate([np.broadcast_to(state.qd, (n, 1, 6)), qds[:, :-1]], axis=1)
        speed = np.maximum(np.abs(before), np.abs(qds))
        speed = speed.reshape(n, m // stride, stride, 6).max(axis=2)
        travel = stride * dt_sub * (speed @ setup.checker.edge_bound.weights)
    ceiling = None
    if below is not None:  # one per sample (travel is (n, samples) between substeps)
        ceiling = np.ravel(travel + (below + _CEILING_SLACK)) if between_substeps \
            else below + _CEILING_SLACK
    clear = state.obstacles.clearance(setup.checker, qs[:, picked].reshape(-1, 6),
                                      np.tile(times, n), ceiling)
    clear = clear.reshape(n, len(picked))
    if between_substeps:
        clear = clear - travel
    return clear


def rollout_clearance(setup: ControlSetup, state: WorldState, qs: np.ndarray, qds: np.ndarray,
                      between_substeps: bool, samples: np.ndarray | None = None,
                      below: float | None = None) -> np.ndarray:
    """Worst predicted clearance [m] (n,) of each rollout (``rollout_clearances``, ``below``
    as there); ``samples`` (n,), optional: only the first ``samples[i]`` substeps of rollout i
    count (at least one)."""
    clear = rollout_clearances(setup, state, qs, qds, between_substeps, below=below)
    if samples is not None:
        m = clear.shape[1]
        clear = np.where(np.arange(m) < np.maximum(samples, 1)[:, None], clear, np.inf)
    return clear.min(axis=1)


class SafetyFilter:
    """Predicted-clearance check of actions and the evasive fallback (see module docstring).

    ``between_substeps``: the clearance of each rollout sample is also reduced by how far any
    point of the arm can travel within the substep before it (the joint-to-Cartesian motion
    bound of ``checker.edge_bound`` times the larger servo speed at the substep's two ends), so
    that a check holds at every instant, not only at the samples (the observation-only
    policy's filter; the privileged one checks the samples).
    """

    def __init__(self, setup: ControlSetup, config: SafetyConfig,
                 between_substeps: bool = False) -> None:
        self.setup = setup
        self.config = config
        self.between_substeps = bool(between_substeps)
        self.last_predicted_safe = True  # whether the last fallback action was predicted safe

    def rollout(self, state: WorldState, actions: np.ndarray, n_first: int = 1,
                n_brake: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The servo's positions and velocities (n, substeps, 6) for actions (n, 6) from
        ``state``: held ``n_first`` periods, then braking ``n_brake`` periods (default
        ``safety_steps``; ``hold_then_brake``)."""
        s, arm = self.setup, self.setup.arm
        n_brake = self.config.safety_steps if n_brake is None else n_brake
        v_cmd = command_velocity(actions, state.q, s.velocity_mode, s.control_dt, arm.lower,
                                 arm.upper, arm.max_velocity)
        return hold_then_brake(s, state.q, state.qd, v_cmd, n_first, n_brake)

    def clearances(self, state: WorldState, actions: np.ndarray, n_first: int = 1,
                   n_brake: int | None = None, per_period: bool = False) -> np.ndarray:
        """Predicted clearance [m] (n, samples) of each action (n, 6) from ``state``: held
        ``n_first`` periods, then braking ``n_brake`` periods (default ``safety_steps``),
        after each substep (or, ``per_period``, after each control period: a cheaper score,
        see ``rollout_clearances``' ``stride``)."""
        s = self.setup
        qs, qds = self.rollout(state, actions, n_first, n_brake)
        stride = s.physics_substeps if per_period else 1
        return rollout_clearances(s, state, qs, qds, self.between_substeps, stride)

    def likely_clearances(self, state: WorldState, actions: np.ndarray, n_first: int
                          ) -> np.ndarray:
        """Most likely clearance [m] (n, periods) of each action (n, 6) held ``n_first``
        periods, then braking ``safety_steps``, after each control period
        (``obstacles.likely_clearance``: the obstacles moving on as observed)."""
        s = self.setup
        qs = self.rollout(state, actions, n_first)[0][:, s.physics_substeps - 1::s.physics_substeps]
        times = state.time + s.control_dt * np.arange(1, qs.shape[1] + 1)
        return state.obstacles.likely_clearance(s.checker, qs.reshape(-1, 6),
                                                np.tile(times, len(qs))).reshape(qs.shape[:2])

    def worst_clearance(self, state: WorldState, actions: np.ndarray, n_first: int = 1,
                        n_brake: int | None = None) -> np.ndarray:
        """Worst predicted clearance [m] of each action (n, 6) from ``state``: held
        ``n_first`` periods (the same action each period), then braking ``n_brake`` periods
        (default ``safety_steps``)."""
        return self.clearances(state, actions, n_first, n_brake).min(axis=1)

    def is_safe(self, state: WorldState, action: np.ndarray) -> bool:
        """Whether the servo's motion for ``action`` (6,) held over the next ``held_periods``
        periods keeps ``min_clearance`` (no braking periods: a plan's next step)."""
        worst = self.worst_clearance(state, action[None], n_first=self.config.held_periods,
                                     n_brake=0)[0]
        return not worst < self.config.min_clearance

    def evasive_candidates(self, state: WorldState, last_action: np.ndarray,
                           rng: np.random.Generator) -> np.ndarray:
        """Evasive actions (n, 6), holding still first: the reversal of ``last_action``, unit
        moves of each joint, the direction of steepest clearance increase (finite differences)
        and ``n_candidates`` random actions (from ``rng``), at full and half amplitude."""
        s, arm, q = self.setup, self.setup.arm, state.q
        h = 1e-3 * arm.max_velocity
        probe = np.clip(q + np.vstack([np.diag(h), -np.diag(h)]), arm.lower, arm.upper)
        clear = state.obstacles.clearance(s.checker, probe, state.time + s.control_dt)
        grad = (clear[:6] - clear[6:]) / (2 * h) * arm.max_velocity
        norm = np.max(np.abs(grad))
        ascent = grad / norm if norm > 0 else np.zeros(6)
        base = np.vstack([-last_action, np.eye(6), -np.eye(6), ascent,
                          rng.uniform(-1.0, 1.0, (self.config.n_candidates, 6))])
        return np.vstack([np.zeros(6), base, 0.5 * base])

    def fallback(self, state: WorldState, last_action: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
        """An evasive action (6,): the candidate whose longer rollout keeps the most clearance.

        Candidates: ``evasive_candidates``. Each is rolled out held for
        ``escape_steps`` periods and then braking (scored once per period); among those that
        are safe over the next period and braking (checked after every substep), the largest
        worst-case clearance wins; when none is, the one whose held rollout keeps the most
        clearance from the obstacles moving on as observed (``likely_clearances``: an escape
        from where they are heading, not from everywhere they could be).
        """
        c = self.config
        candidates = self.evasive_candidates(state, last_action, rng)
        short = self.worst_clearance(state, candidates)
        along = self.clearances(state, candidates, n_first=c.escape_steps, per_period=True)
        long = along.min(axis=1)
        score = np.where(short >= c.min_clearance, np.minimum(short, long), -np.inf)
        if not np.any(np.isfinite(score)):
            score = self.likely_clearances(state, candidates, c.escape_steps).min(axis=1)
        best = 0 if score[0] >= c.comfortable_clearance else int(np.argmax(score))
        self.last_predicted_safe = bool(short[best] >= c.min_clearance)
        return candidates[best]  # holding still first, when it is safe enough: wait for a plan
