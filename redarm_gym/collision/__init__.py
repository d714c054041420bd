"""Collision geometry and queries: obstacle primitives, the arm's capsules, the checker.

``CollisionChecker`` is imported on first access (PEP 562) so that ``redarm_gym.obstacles``, which
needs the primitives, can be imported first without an import cycle (checker -> obstacles).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from redarm_gym.collision.errors import CollisionQueryError, GeometryError
from redarm_gym.collision.primitives import Box, Primitive, Sphere

if TYPE_CHECKING:  # pragma: no cover
    from redarm_gym.collision.checker import CollisionChecker

__all__ = ["Box", "CollisionChecker", "CollisionQueryError", "GeometryError", "Primitive",
           "Sphere"]


def __getattr__(name: str) -> Any:
    if name == "CollisionChecker":
        from redarm_gym.collision.checker import CollisionChecker

        return CollisionChecker
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
