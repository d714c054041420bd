"""The obstacles' swept volumes: the basis of the offline check that a scenario is solvable.

Sufficient condition: a joint-space path from ``q_start`` to ``q_goal`` that avoids the
volume every obstacle sweeps over the episode (each obstacle copied along its motion densely
enough that the copies cover the sweep) is collision-free whatever its timing, so executing
it in the env at any speed cannot hit an obstacle. Any static-obstacle planner can search for
one on ``swept_shapes`` (``benchmarks/bench_env.py --solvable`` uses OMPL's RRTConnect through
``planners``). Scenarios whose solution needs timing (waiting for an obstacle to pass) are
not confirmed this way: the share confirmed is a lower bound of the solvable share.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from redarm_gym.collision import Box, Sphere
from redarm_gym.collision.obstacles import MovingObstacle


def swept_shapes(obstacles: Sequence[MovingObstacle], horizon: float,
                 spacing: float = 0.25) -> list[Sphere | Box]:
    """Static copies of each obstacle along its motion over [0, horizon] [s], consecutive
    copies at most ``spacing`` x its size apart (so a margin of ~1 % of the size covers the
    gaps between them)."""
    out: list[Sphere | Box] = []
    for ob in obstacles:
        shape = ob.shape
        size = shape.radius if isinstance(shape, Sphere) else float(np.min(shape.half_extents))
        step = spacing * size / max(ob.max_speed, 1e-9)  # [s] between copies
        n = 1 if ob.max_speed == 0 else int(np.ceil(horizon / step)) + 1
        for p in ob.position_at(np.linspace(0.0, horizon, n)):
            out.append(shape.moved_to(p))
    return out
