"""``SpeedFollower``: one path, its speed chosen each step so that braking stays safe.

Path-velocity decomposition. The planner gives a geometric path from the current configuration
to the goal, planned against the obstacles where they are now and where they would be within
``nominal_sweep`` if they kept their observed velocities (a guess that only shapes the path;
safety never rests on it), with the arm inflated by ``safety_margin`` (then, if that fails, not
inflated); the follower then chooses, every control period, how fast to move along it
(``PathSpeedConfig.rates``: forwards at full speed, slower, holding its place on the path,
backing along it). For each rate the env's servo is rolled out tracking the path at that rate
for one period and then braking to rest and resting (``path_track.track_rollouts``); the first
rate in order whose rollout keeps ``min_clearance`` from the predicted obstacles at every
instant is taken. When none does, the safety filter's evasive fallback acts instead
(``SafetyFilter.fallback``).

What this guarantees, with the observation-only predictions (``ReachableSets``) and under the
policy's stated assumptions (obstacles within the tier's bounds, the env's servo): an accepted
action keeps ``min_clearance`` over the next period, and after it the arm can still brake to
rest and stay clear until ``rest_time`` after it stops; the next step's reachable sets lie
inside this step's, so braking stays available at every later step until the arm rests. It is
passive safety: a resting arm can be reached by an obstacle within the bounds, and then only
the fallback acts (without a guarantee when no candidate is predicted safe).

The path is re-planned when the arm has made no progress along it for ``stall_time``, when an
evasive action took the arm off it, or when it is blocked: an obstacle where it is now sits on
the part of the path ahead (then the new path replaces the old one only if it is not longer
than what remains of the old one by more than ``detour``; else the arm keeps its path and
waits for the obstacle to pass). A replan runs after the step's action is chosen, from the
configuration that action takes the arm to, with what is left of the step's ``step_budget``,
so that a step's compute stays bounded (a replan that finds too little time left waits for the
next step); the new path is followed from the next step. With a ``search_budget``
(``PathSpeedConfig``), a replan is one planning call sliced over steps
(``sliced_search``): each step runs it with what is left of its ``step_budget`` while the
arm goes on under its current path or the fallback, the second problem (the arm not
inflated) follows when the first fails, and the path found is followed from where the arm is
then (prefixed by the straight motion from there to the search's start). Guessed obstacle
positions that already touch the arm at the start or at the goal are left out of the planning
problem (an obstacle heading for the arm would otherwise leave no path to plan).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from planners.base import Planner
from planners.control.config import FollowerConfig
from planners.control.follower import FollowerBase, StepStats
from planners.control.path_track import PathTrack, track_rollouts
from planners.control.prediction import ObstacleBounds, ReachableSets, slice_edges
from planners.control.safety import rollout_clearance
from planners.control.sliced_search import SlicedSearch
from planners.control.timed_plan import time_path
from planners.control.world import ControlSetup, WorldState
from planners.problem import Problem
from redarm_gym.collision import CollisionChecker, Sphere
from redarm_gym.envs.servo import action_for_target

AHEAD_SAMPLES = 24  # path samples checked ahead for a blocking obstacle
NOMINAL_STEP = 0.25  # [s] between the obstacles' nominal future positions planned around
MIN_SLICE = 1e-3  # [s] the least time left in a step for which a sliced search goes on


class SpeedFollower(FollowerBase):
    """Follows planned paths of ``planner`` at checked speeds in one env (module docstring)."""

    def __init__(self, planner: Planner, setup: ControlSetup,
                 config: FollowerConfig | None = None, seed: int = 0,
                 between_substeps: bool = True) -> None:
        super().__init__(planner, setup, config, seed, between_substeps)
        rep = self.config.replanning
        self.checkers = (CollisionChecker(setup.arm, margin=rep.safety_margin), setup.checker)
        arm = setup.arm
        ratios = arm.max_acceleration / arm.max_velocity
        self.stop_rate = 0.9 * float(np.min(ratios))  # [1/s] path-rate deceleration within limits
        sp = self.config.path_speed
        brake = float(np.max(arm.max_velocity / arm.max_acceleration))
        self.n_brake = math.ceil((brake + sp.rest_time) / setup.control_dt) + 1
        self.rest_substeps = math.ceil(sp.rest_time / setup.control_dt * setup.physics_substeps)
        self.rates = np.asarray(sp.rates, dtype=np.float64)
        self.reset()
        self._warm()

    def _warm(self) -> None:
        """Run one step on a made-up scene (a far sphere, a goal nearby) and the evasive
        fallback, then forget them: the compiled kernels a step uses load now, not within the
        first timed steps."""
        arm, s = self.setup.arm, self.setup
        q = 0.5 * (arm.lower + arm.upper)
        edges = slice_edges(s.control_dt, 1.0, 0.25, until=2.0)
        far = ReachableSets(np.full((1, 3), 100.0), np.zeros((1, 3)), np.ones(1), 0.0,
                            ObstacleBounds(1.0, 1.0), edges, s.control_dt / s.physics_substeps)
        state = WorldState(0.0, q, np.zeros(6), q + 0.05 * (arm.upper - arm.lower), far)
        for k in range(2):
            self.act(replace(state, time=k * s.control_dt))
        self._replan_reason(state)
        self._after(state, self.safety.fallback(state, np.zeros(6), self.rng))
        self.reset()
        self.stats = StepStats()

    def reset(self) -> None:
        """Forget the path and any search under way (new episode)."""
        if getattr(self, "search", None) is not None:
            self.search.search.cancel()
        self.search: _Pending | None = None
        self.track: PathTrack | None = None
        self._timed: tuple[PathTrack, Any] | None = None
        self.sigma = 0.0
        self.goal: np.ndarray | None = None
        self.last_time = -np.inf
        self.last_action = np.zeros(6)
        self.progress_time = -np.inf  # last time sigma advanced
        self.next_replan_time = -np.inf
        self.failed_replans = 0  # consecutive failed replans (``retry_backoff``)

    @property
    def trajectory(self) -> Any:
        """The current path as TOPP-RA + Ruckig time it at full speed (``time_path``; computed
        on first access per path, for plots and checks: the follower itself moves along the
        path at the speeds it checks), or None."""
        if self.track is None:
            return None
        if self._timed is None or self._timed[0] is not self.track:
            self._timed = (self.track, time_path(self.track.waypoints, self.setup.arm))
        return self._timed[1]

    # -- one control step ------------------------------------------------------------------
    def act(self, state: WorldState) -> np.ndarray:
        """The action (6,) in [-1, 1] for ``state``."""
        t_start = time.perf_counter()
        t = state.time
        if t < self.last_time or self.goal is None or not np.allclose(self.goal, state.q_goal):
            self._new_episode(state)
        self.last_time = t
        rep = self.config.replanning
        sliced = self._sliced()
        if self.track is None and self.search is None and t >= self.next_replan_time:
            # nothing to follow: plan first
            self._replan(state, state.q, t_start + self.config.path_speed.step_budget
                         if sliced else time.perf_counter() + rep.plan_budget)
        action = None
        if self.track is not None:
            action = self._path_action(state)
        if action is None:
            self.stats.n_safety_overrides += 1
            action = self.safety.fallback(state, self.last_action, self.rng)
            if not self.safety.last_predicted_safe:
                self.stats.unguarded_times.append(state.time)
        self.last_action = action
        # with what is left of the step's budget, from where this action takes the arm
        deadline = t_start + self.config.path_speed.step_budget
        if self.search is not None:  # a sliced search goes on
            self._search_slice(state, self._after(state, action), deadline)
        elif t >= self.next_replan_time and (
                rep.call_budget(deadline) is not None
                or (sliced and deadline - time.perf_counter() >= MIN_SLICE)):
            reason = self._replan_reason(state)
            if reason is not None:
                self._replan(state, self._after(state, action), deadline,
                             keep_shorter=reason == "blocked")
        self.stats.step_times.append(time.perf_counter() - t_start)
        return action

    def _after(self, state: WorldState, action: np.ndarray) -> np.ndarray:
        """The configuration (6,) the env's servo reaches one period after ``action``."""
        return self.safety.rollout(state, action[None], 1, 0)[0][0, -1]

    def _lead(self, q: np.ndarray) -> float:
        """[s] of full-speed motion between the path point and ``q``."""
        return float(np.max(np.abs(self.track.at(self.sigma) - q) / self.setup.arm.max_velocity))

    def _replan_reason(self, state: WorldState) -> str | None:
        """Why the path must be re-planned now ("none", "stalled", "off path", "blocked"), or
        None."""
        sp = self.config.path_speed
        if self.track is None:
            return "none"
        if state.time - self.progress_time >= sp.stall_time:
            return "stalled"
        if self._lead(state.q) > sp.off_path:
            return "off path"
        return "blocked" if self._blocked(state) else None

    def _blocked(self, state: WorldState) -> bool:
        """Whether an obstacle, where it is now, sits on the path ahead."""
        if self.track.length - self.sigma <= 0.0:
            return False
        ahead = np.linspace(self.sigma, self.track.length, AHEAD_SAMPLES)
        q = np.stack([self.track.at(s) for s in ahead])
        return bool(np.any(state.obstacles.in_collision(self.setup.checker, q, state.time)))

    def _path_action(self, state: WorldState) -> np.ndarray | None:
        """The action of the first rate whose rollout stays clear, or None."""
        s, sp = self.setup, self.config.path_speed
        qs, qds, sigmas, targets = track_rollouts(
            self.track, state.q, state.qd, self.sigma, self.rates, 1, self.n_brake, s.arm,
            s.control_dt, s.physics_substeps, sp.lead_max, self.stop_rate)
        samples = self._until_rested(qds)
        c = None
        min_clearance = self.config.safety.min_clearance
        for rows in (slice(0, 1), slice(1, len(qs))):  # the first rate alone: mostly it is safe
            if rows.start >= len(qs):
                break
            worst = rollout_clearance(s, state, qs[rows], qds[rows], self.between_substeps,
                                      samples[rows], below=min_clearance)
            safe = np.flatnonzero(worst >= min_clearance)
            if len(safe):
                c = int(safe[0]) + rows.start
                break
        if c is None:
            return None
        if sigmas[c] > self.sigma + 1e-12 or self.track.length - self.sigma <= 1e-9:
            self.progress_time = state.time
        self.sigma = float(sigmas[c])
        return action_for_target(targets[c], state.q, s.control_dt, s.arm.max_velocity)

    def _until_rested(self, qds: np.ndarray) -> np.ndarray:
        """Substeps (n,) of each rollout that count: until ``rest_time`` after the arm rests
        (after the first period; the rest of the rollout is the arm resting longer)."""
        n_sub = self.setup.physics_substeps
        moving = np.any(qds[:, n_sub:] != 0.0, axis=2)  # the servo brakes to exactly zero
        last = moving.shape[1] - np.argmax(moving[:, ::-1], axis=1)  # past the last moving
        last = np.where(np.any(moving, axis=1), last, 0)
        return n_sub + last + self.rest_substeps

    # -- planning --------------------------------------------------------------------------
    def _apart_from(self, shapes: tuple, Q: np.ndarray) -> tuple:
        """The ``shapes`` whose bounding balls keep clear of the arm, inflated by
        ``safety_margin``, at every configuration of ``Q`` (k, 6): a guessed obstacle on the
        start or the goal would leave no path to plan (an obstacle heading for the arm)."""
        if not shapes:
            return shapes
        checker = self.setup.checker
        caps = checker.capsules_in_world(Q).reshape(-1, 6)  # (k C, 6) segments
        cap_r = np.tile(checker.arm_arrays.cap_r, len(Q)) + self.config.replanning.safety_margin
        centres = np.array([sh.center for sh in shapes])
        radii = np.array([sh.radius if isinstance(sh, Sphere) else np.linalg.norm(sh.half_extents)
                          for sh in shapes])
        a, ab = caps[:, :3], caps[:, 3:] - caps[:, :3]
        w = np.clip(np.einsum("ncd,cd->nc", centres[:, None] - a[None], ab)
                    / np.maximum(np.einsum("cd,cd->c", ab, ab), 1e-12), 0.0, 1.0)
        gap = np.linalg.norm(centres[:, None] - (a[None] + w[..., None] * ab[None]), axis=2)
        keep = np.all(gap > cap_r[None] + radii[:, None], axis=1)
        return tuple(sh for sh, k in zip(shapes, keep, strict=True) if k)

    def _replan(self, state: WorldState, start: np.ndarray, deadline: float,
                keep_shorter: bool = False) -> None:
        """A new path from ``start`` (6,) to the goal, around the obstacles of ``state`` (kept:
        the old one, or a straight line, when every planning call fails; with
        ``keep_shorter``, the old one when the new one is longer than what remains of it by
        more than ``detour``). The planning calls (arm inflated by ``safety_margin``, then
        not) share the wall-clock time until ``deadline`` (a ``time.perf_counter`` instant),
        unless ``max_iterations`` bounds them (``ReplanningConfig.call_budget``)."""
        t_start = time.perf_counter()
        self.stats.n_replans += 1
        rep = self.config.replanning
        problems = self._problems(state, start)
        if self._sliced():
            self.search = _Pending(problems, keep_shorter, self._new_search(problems[0]))
            self._search_slice(state, problems[0].start, deadline, t_start)
            return
        waypoints = None
        for problem in problems:
            call_budget = rep.call_budget(deadline)
            if call_budget is None:
                break  # the first call spent the planning budget
            result = self.planner.plan(problem, time_budget=call_budget,
                                       max_iterations=rep.max_iterations,
                                       seed=int(self.rng.integers(2**31)))
            if result.success:
                waypoints = np.asarray(result.waypoints, dtype=np.float64)
                break
        self._adopt(state, problems[0].start, waypoints, keep_shorter)
        self.stats.replan_times.append(time.perf_counter() - t_start)

    def _problems(self, state: WorldState, start: np.ndarray) -> list[Problem]:
        """The planning problems from ``start`` (6,) to the goal around the obstacles of
        ``state``: one per checker (arm inflated by ``safety_margin``, then not)."""
        arm, t, sp = self.setup.arm, state.time, self.config.path_speed
        start = np.clip(start, arm.lower, arm.upper)
        obstacles = state.obstacles.snapshots(t, (0.0,))
        if sp.plan_sweep > 0.0:
            obstacles = state.obstacles.dense_sweep(t, sp.plan_sweep)
        if sp.nominal_sweep > 0.0:
            offsets = np.arange(1, math.ceil(sp.nominal_sweep / NOMINAL_STEP) + 1) * NOMINAL_STEP
            guesses = state.obstacles.nominal(t, offsets)
            obstacles = obstacles + self._apart_from(guesses, np.stack([start, state.q_goal]))
        return [Problem(arm.lower, arm.upper, start, state.q_goal, checker, obstacles, t)
                for checker in self.checkers]

    # -- sliced searches (wall-clock budgets with a search_budget) -------------------------
    def _sliced(self) -> bool:
        """Whether planning runs as searches sliced over steps (``search_budget`` > 0, no
        ``max_iterations``, a planner that can be sliced)."""
        return (self.config.path_speed.search_budget > 0.0
                and self.config.replanning.max_iterations is None and self.planner.sliceable)

    def _new_search(self, problem: Problem) -> SlicedSearch:
        return SlicedSearch(self.planner, problem, self.config.path_speed.search_budget,
                            seed=int(self.rng.integers(2**31)))

    def _search_slice(self, state: WorldState, start: np.ndarray, deadline: float,
                      t_start: float | None = None) -> None:
        """Run the pending search until ``deadline`` (a ``time.perf_counter`` instant); when it
        ends, the next problem's search starts (the arm not inflated), or the path is adopted
        from ``start`` (6,), where the arm will be after this step."""
        if t_start is None and deadline - time.perf_counter() < MIN_SLICE:
            return  # no time left in this step
        t_start = time.perf_counter() if t_start is None else t_start
        pending = self.search
        pending.steps += 1
        waypoints = None
        finished = False
        while deadline - time.perf_counter() >= MIN_SLICE:
            if not pending.search.run_slice(deadline - time.perf_counter()):
                break
            result = pending.search.result
            if result.success:
                waypoints, finished = np.asarray(result.waypoints, dtype=np.float64), True
                break
            pending.index += 1
            if pending.index >= len(pending.problems):
                finished = True
                break
            pending.search = self._new_search(pending.problems[pending.index])
        self.stats.replan_times.append(time.perf_counter() - t_start)
        if not finished:
            return
        self.search = None
        self.stats.search_steps.append(pending.steps)
        arm = self.setup.arm
        start = np.clip(start, arm.lower, arm.upper)
        if waypoints is not None and not np.allclose(waypoints[0], start, rtol=0.0, atol=1e-9):
            waypoints = np.vstack([start, waypoints])  # the arm moved while the search ran
        self._adopt(state, start, waypoints, pending.keep_shorter)

    def _adopt(self, state: WorldState, start: np.ndarray, waypoints: np.ndarray | None,
               keep_shorter: bool) -> None:
        """Follow ``waypoints`` (None: the planning failed) from the next step, under the rules
        of ``_replan``."""
        rep, t, sp = self.config.replanning, state.time, self.config.path_speed
        self.failed_replans = self.failed_replans + 1 if waypoints is None else 0
        backoff = min(2 ** min(max(self.failed_replans - 1, 0), 30), sp.retry_backoff)
        self.next_replan_time = t + backoff * rep.retry_steps * self.setup.control_dt - 1e-9
        if waypoints is None:
            self.stats.n_failed_replans += 1
            if self.track is not None:
                return
            waypoints = np.stack([start, state.q_goal])
        track = PathTrack(waypoints, self.setup.arm.max_velocity)
        if (keep_shorter and self.track is not None
                and track.length > self.track.length - self.sigma + sp.detour):
            return
        self.track = track
        self.sigma = 0.0
        self.progress_time = t


@dataclass
class _Pending:
    """A sliced replan under way: its problems (one per checker), whether the new path must be
    shorter (``detour``), the search of the problem at ``index``."""

    problems: list[Problem]
    keep_shorter: bool
    search: SlicedSearch
    index: int = 0
    steps: int = 0  # steps that ran a slice of it
