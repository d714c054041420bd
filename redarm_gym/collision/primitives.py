"""Obstacle primitives in the base frame {0}: ``Sphere`` and oriented ``Box``. Units: metres."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from redarm_gym.collision.errors import GeometryError


def vec3(value: object, name: str) -> np.ndarray:
    """``value`` as a read-only float64 (3,) array; ``GeometryError`` names ``name`` if bad."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise GeometryError(f"{name} must be 3 finite numbers, got {value!r}")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (3, 3) from a unit quaternion drawn with ``rng``."""
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@dataclass(frozen=True, eq=False)
class Sphere:
    """A sphere: ``center`` (3,) [m], ``radius`` > 0 [m]."""

    center: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", vec3(self.center, "center"))
        r = float(self.radius)
        if not (np.isfinite(r) and r > 0):
            raise GeometryError(f"radius must be a positive finite number, got {self.radius!r}")
        object.__setattr__(self, "radius", r)

    def moved_to(self, center: object) -> Sphere:
        """The same sphere with its centre at ``center`` [m]."""
        return Sphere(center=center, radius=self.radius)


@dataclass(frozen=True, eq=False)
class Box:
    """An oriented box: ``center`` (3,) [m], ``half_extents`` (3,) > 0 [m], ``rotation`` (3, 3).

    ``rotation`` maps box-frame vectors to the base frame (columns are the box axes).
    """

    center: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", vec3(self.center, "center"))
        he = vec3(self.half_extents, "half_extents")
        if not np.all(he > 0):
            raise GeometryError(f"half_extents must be positive, got {self.half_extents!r}")
        object.__setattr__(self, "half_extents", he)
        rot = np.asarray(self.rotation, dtype=np.float64)
        if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
            raise GeometryError(f"rotation must be a finite 3x3 matrix, got shape {rot.shape}")
        if not np.allclose(rot.T @ rot, np.eye(3), atol=1e-9) or np.linalg.det(rot) < 0:
            raise GeometryError("rotation must be a proper rotation matrix (orthonormal, det = +1)")
        rot = rot.copy()
        rot.setflags(write=False)
        object.__setattr__(self, "rotation", rot)

    def moved_to(self, center: object) -> Box:
        """The same box with its centre at ``center`` [m]."""
        return Box(center=center, half_extents=self.half_extents, rotation=self.rotation)


Primitive = Sphere | Box
"""A static obstacle primitive; ``collision.obstacles.Obstacle`` adds ``MovingObstacle``."""


def random_shape(rng: np.random.Generator, center: object, size: float) -> Primitive:
    """A sphere of diameter ``size`` [m] or (probability 1/2) a randomly rotated box whose edges
    are ``size`` times uniform factors in [0.4, 1], centred at ``center`` [m]."""
    if rng.random() < 0.5:
        return Sphere(center=center, radius=0.5 * size)
    return Box(center=center, half_extents=0.5 * size * rng.uniform(0.4, 1.0, 3),
               rotation=random_rotation(rng))
