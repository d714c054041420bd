"""``Problem``: one motion-planning query (bounds, start, goal, checker, obstacles)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from planners.errors import ProblemError
from redarm_gym.collision.primitives import Box, Sphere


def _vec6(value: object, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.shape != (6,) or not np.all(np.isfinite(arr)):
        raise ProblemError(f"{name} must be 6 finite joint values (rad/m), got {value!r}")
    arr.setflags(write=False)
    return arr


def is_static(obstacle: object) -> bool:
    """True for a static primitive (``Sphere`` / ``Box``), False for a ``MovingObstacle``."""
    return isinstance(obstacle, Sphere | Box)


@dataclass(frozen=True, eq=False)
class Problem:
    """A planning query in joint space q = (theta1, theta2, d3, d4, theta5, theta6) [rad, m].

    ``obstacles`` holds static primitives (``Sphere``/``Box``) and/or ``MovingObstacle``s.
    ``start_time`` [s] is the time at which the robot is at ``start`` (the env's ``sim_time``);
    the geometric planners plan against the obstacles at that instant (``frozen()``), the
    scripted policy checks its timed plans against the obstacles' predicted motion.
    """

    lower: np.ndarray
    upper: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    checker: Any
    obstacles: tuple = field(default_factory=tuple)
    start_time: float = 0.0

    def __post_init__(self) -> None:
        lower, upper = _vec6(self.lower, "lower"), _vec6(self.upper, "upper")
        if not np.all(lower < upper):
            raise ProblemError(f"lower must be < upper on every joint, got {lower} / {upper}")
        start, goal = _vec6(self.start, "start"), _vec6(self.goal, "goal")
        tol = 1e-9
        for name, q in (("start", start), ("goal", goal)):
            if np.any(q < lower - tol) or np.any(q > upper + tol):
                raise ProblemError(f"{name} {q} is outside the joint limits [{lower}, {upper}]")
        for o in self.obstacles:
            if not (is_static(o) or hasattr(o, "state_at")):
                raise ProblemError(f"obstacles must be Sphere, Box or MovingObstacle, got {o!r}")
        if not np.isfinite(self.start_time):
            raise ProblemError(f"start_time must be finite, got {self.start_time!r}")
        for name, v in (("lower", lower), ("upper", upper), ("start", start), ("goal", goal)):
            object.__setattr__(self, name, v)
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "start_time", float(self.start_time))

    @classmethod
    def create(
        cls,
        checker: Any,
        start: object,
        goal: object | None = None,
        *,
        target: object | None = None,
        obstacles: Sequence[object] = (),
        arm: Any | None = None,
        start_time: float = 0.0,
    ) -> Problem:
        """Build a problem from a goal configuration or a tool ``target`` (resolved by ``arm.ik``).

        ``arm`` defaults to ``checker.arm``; its joint limits are the bounds.
        """
        arm = arm if arm is not None else checker.arm
        if (goal is None) == (target is None):
            raise ProblemError("give exactly one of goal (configuration) or target (tool pose)")
        if goal is None:
            goal = arm.ik(target, q_prev=np.asarray(start, dtype=np.float64))
        return cls(arm.lower, arm.upper, start, goal, checker, tuple(obstacles), start_time)

    @classmethod
    def from_env(cls, env: Any, frozen: bool = False) -> Problem:
        """The env's current query: q -> q_goal among its obstacles at ``sim_time``.

        ``frozen=True`` replaces each moving obstacle by its shape at the current time.
        """
        u = env.unwrapped
        problem = cls(u.arm.lower, u.arm.upper, np.clip(u.q, u.arm.lower, u.arm.upper),
                      u.q_goal, u.checker, tuple(u.obstacles), float(u.sim_time))
        return problem.frozen() if frozen else problem

    @property
    def is_static(self) -> bool:
        """True when every obstacle is a static primitive."""
        return all(is_static(o) for o in self.obstacles)

    def obstacles_at(self, t: float) -> tuple:
        """The obstacles as static primitives at time ``t`` [s]."""
        return tuple(o if is_static(o) else o.state_at(float(t)) for o in self.obstacles)

    def frozen(self, t: float | None = None) -> Problem:
        """The same problem with every obstacle held at its state at ``t`` (default start_time)."""
        if self.is_static and t is None:
            return self
        return replace(self, obstacles=self.obstacles_at(self.start_time if t is None else t))

    def with_start(self, start: object, start_time: float | None = None) -> Problem:
        """The same problem from another start configuration (and time)."""
        return replace(self, start=start,
                       start_time=self.start_time if start_time is None else start_time)
