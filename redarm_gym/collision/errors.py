"""Exceptions of the collision package and of the obstacle models."""

from __future__ import annotations


class GeometryError(ValueError):
    """Bad geometry or motion parameters (negative radius, non-finite centre, bad bounds, ...)."""


class CollisionQueryError(ValueError):
    """Bad input to a collision query (wrong shapes, NaN configurations, missing times, ...)."""
