"""Shared scenarios for the trajectory tests: the arm's limits and seeded random paths."""

from __future__ import annotations

import numpy as np
import pytest

from redarm_gym.robot import RedArm


@pytest.fixture(scope="session")
def arm() -> RedArm:
    return RedArm()


def random_walk_path(arm: RedArm, n: int, seed: int, step: float = 0.05) -> np.ndarray:
    """n waypoints: a seeded random walk from the home posture, steps of ``step`` x joint range,
    clipped to the joint limits (clipping can create reversals: cusps are exercised too)."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=(n - 1, 6)) * step * (arm.upper - arm.lower)
    walk = arm.q_home + np.concatenate([np.zeros((1, 6)), np.cumsum(steps, axis=0)])
    return np.clip(walk, arm.lower, arm.upper)


class ToyDynamics:
    """A rigid-body-like model (constant coupled inertia, Coriolis quadratic in qd, gravity
    G cos(q)): tau = M qdd + C (qd * qd) + G cos(q). Batched over leading dimensions."""

    def __init__(self, scale: float = 1.0) -> None:
        self.M = scale * (np.diag([800.0, 900.0, 600.0, 400.0, 150.0, 20.0])
                          + 30.0 * (np.ones((6, 6)) - np.eye(6)))
        self.C = scale * 50.0 * np.eye(6)[::-1]
        self.G = scale * np.array([0.0, 4000.0, 2000.0, 1500.0, 300.0, 5.0])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return self.G * np.cos(q)

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return qdd @ self.M.T + (qd * qd) @ self.C.T + self.gravity(q)


@pytest.fixture(scope="session")
def walk():
    """The ``random_walk_path`` scenario generator."""
    return random_walk_path


@pytest.fixture(scope="session")
def toy_dynamics() -> ToyDynamics:
    return ToyDynamics()
