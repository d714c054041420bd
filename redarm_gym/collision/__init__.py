"""Collision geometry and queries: obstacle primitives and motion models, the arm's capsules, the
batched checker."""

from __future__ import annotations

from redarm_gym.collision.checker import CollisionChecker
from redarm_gym.collision.errors import CollisionQueryError, GeometryError
from redarm_gym.collision.obstacles import (
    ConstantVelocity,
    MotionModel,
    MovingObstacle,
    Obstacle,
    Patrol,
    Static,
)
from redarm_gym.collision.primitives import Box, Primitive, Sphere

__all__ = [
    "Box",
    "CollisionChecker",
    "CollisionQueryError",
    "ConstantVelocity",
    "GeometryError",
    "MotionModel",
    "MovingObstacle",
    "Obstacle",
    "Patrol",
    "Primitive",
    "Sphere",
    "Static",
]
