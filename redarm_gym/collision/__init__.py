"""Collision geometry and queries: obstacle primitives, the arm's capsules, the checker."""

from redarm_gym.collision.checker import CollisionChecker
from redarm_gym.collision.errors import CollisionQueryError, GeometryError
from redarm_gym.collision.primitives import Box, Obstacle, Sphere

__all__ = ["Box", "CollisionChecker", "CollisionQueryError", "GeometryError", "Obstacle", "Sphere"]
