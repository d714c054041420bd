"""``PlanResult`` and the path cost shared by every planner."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.errors import PlannerParameterError

# Per-joint weights of the joint-space path length: 1 per rad for revolute joints and 1 per m
# for the prismatic joints d3, d4 ("1 m ~ 1 rad"); this is also OMPL's RealVectorStateSpace
# metric, so costs of every planner are comparable as they are.
COST_WEIGHTS = np.ones(6)
COST_WEIGHTS.setflags(write=False)


def path_cost(waypoints: np.ndarray, weights: np.ndarray = COST_WEIGHTS) -> float | np.ndarray:
    """Weighted joint-space length sum_k ||W (q_{k+1} - q_k)||_2 of paths [rad/m mix].

    ``waypoints`` (..., K, 6): a path of K waypoints or a batch of them; returns a float for
    one path (K, 6), an array (...,) for a batch. A path of fewer than 2 waypoints costs 0;
    another shape raises ``PlannerParameterError``.
    """
    w = np.asarray(waypoints, dtype=np.float64)
    if w.ndim < 2 or w.shape[-1] != 6:
        raise PlannerParameterError(f"waypoints must have shape (..., K, 6), got {w.shape}")
    d = (w[..., 1:, :] - w[..., :-1, :]) * weights  # np.linalg.norm's sums, fewer steps
    cost = np.add.reduce(np.sqrt(np.add.reduce(d * d, axis=-1)), axis=-1)
    return float(cost) if w.ndim == 2 else cost


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What a planner returns.

    ``waypoints`` (K, 6) run from start to goal (empty (0, 6) on failure); every waypoint and
    every straight segment between consecutive ones passed the checker's motion check when
    ``success`` is True. ``cost`` = ``path_cost(waypoints)`` (inf on failure). ``cost_history``
    lists (planning time [s], best cost so far) each time the best cost improved.
    ``planning_time`` [s] is wall-clock (a sliced search's running time: ``planning_time``
    of ``planners.base``), verification included; ``n_collision_checks`` counts
    the configurations the checker evaluated for this call.
    """

    success: bool
    waypoints: np.ndarray
    cost: float
    cost_history: tuple[tuple[float, float], ...]
    planning_time: float
    n_collision_checks: int
    planner: str = ""
    message: str = ""

    @property
    def first_solution_time(self) -> float:
        """Planning time [s] at which the first solution was found (inf if none)."""
        return self.cost_history[0][0] if self.cost_history else float("inf")
