"""The obstacles' swept volumes (the offline solvability check's basis) cover their motion.

That a path avoiding them runs without collision in the env is tested with the path follower,
in tests/planners/control/test_straight_line.py.
"""

import numpy as np
import pytest

from redarm_gym.collision import Sphere
from redarm_gym.collision.obstacles import MovingObstacle, Patrol
from redarm_gym.envs.solvability import swept_shapes


def test_swept_shapes_cover_the_motion():
    ob = MovingObstacle(Sphere(center=(0, 0, 1), radius=0.4),
                        Patrol(np.array([[0, 0, 1.0], [2, 0, 1.0]]), 0.5))
    shapes = swept_shapes([ob], horizon=8.0)
    centres = np.array([s.center for s in shapes])
    assert centres[:, 0].min() == pytest.approx(0.0) and centres[:, 0].max() == pytest.approx(2.0)
    gaps = np.linalg.norm(np.diff(centres, axis=0), axis=1)
    assert gaps.max() <= 0.25 * 0.4 + 1e-9
    assert len(swept_shapes([MovingObstacle(Sphere(center=(0, 0, 1), radius=0.4))], 8.0)) == 1
