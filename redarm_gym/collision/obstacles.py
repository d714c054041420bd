"""Moving obstacles: a shape at t = 0 and a deterministic motion model, evaluated in closed form.

``MovingObstacle(shape, motion)``: ``shape`` (``Sphere`` or ``Box``) is the geometry at t = 0;
``motion`` maps time t [s] to the position of the shape's centre [m] in the base frame {0}.
Every position is a closed-form function of t (no integration), so ``position_at(t)`` is exact
and vectorised for any t, including negative t. Boxes translate only, they never rotate.

Motion models:

- ``Static()``: the centre stays where the shape is.
- ``ConstantVelocity(velocity, bounds_low, bounds_high)``: the centre moves at ``velocity``
  [m/s] and reflects elastically at the faces of the axis-aligned box [bounds_low, bounds_high]
  (the bounds constrain the centre, not the shape's surface). Per axis with L = high - low:
  u = (c0 - low + v t) mod 2L, x = low + (u if u <= L else 2L - u), a triangle wave.
- ``Patrol(points, speed)``: the centre travels back and forth along the polyline ``points``
  (absolute positions [m], the first one is the shape's centre at t = 0) at constant ``speed``
  [m/s]; period 2 * length / speed.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from redarm_gym.collision.errors import GeometryError
from redarm_gym.collision.primitives import Primitive, random_shape, vec3

if TYPE_CHECKING:  # pragma: no cover
    from redarm_gym.robot import RedArm


def _times(t: object) -> np.ndarray:
    arr = np.asarray(t, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise GeometryError(f"time must be finite, got {t!r}")
    return arr


class MotionModel(ABC):
    """Where the centre of an obstacle is at time t, given its centre at t = 0."""

    @abstractmethod
    def center_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Centre [m] (..., 3) in the base frame at times ``t`` (...,) [s], for the centre
        ``start`` (3,) [m] at t = 0 s."""

    @abstractmethod
    def center_velocity_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Velocity [m/s] (..., 3) of the centre at times ``t`` (...,) [s], for the centre
        ``start`` (3,) [m] at t = 0 s (at a reflection or patrol turn: the velocity after it)."""

    @property
    @abstractmethod
    def max_speed(self) -> float:
        """An upper bound [m/s] of the speed of the centre at any time."""

    def check_start(self, start: np.ndarray) -> None:  # noqa: B027 (optional hook)
        """Raise ``GeometryError`` if the model cannot start from ``start``."""


@dataclass(frozen=True)
class Static(MotionModel):
    """No motion."""

    def center_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """``start`` [m] at every time: (..., 3)."""
        return np.broadcast_to(start, (*np.shape(t), 3)).copy()

    def center_velocity_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Zero velocity [m/s]: (..., 3)."""
        return np.zeros((*np.shape(t), 3))

    @property
    def max_speed(self) -> float:
        """0 m/s."""
        return 0.0


@dataclass(frozen=True, eq=False)
class ConstantVelocity(MotionModel):
    """Constant ``velocity`` (3,) [m/s], reflected at the faces of [bounds_low, bounds_high] [m].

    An axis whose velocity component is zero may have equal bounds; otherwise low < high.
    """

    velocity: np.ndarray
    bounds_low: np.ndarray
    bounds_high: np.ndarray

    def __post_init__(self) -> None:
        v = vec3(self.velocity, "velocity")
        lo = vec3(self.bounds_low, "bounds_low")
        hi = vec3(self.bounds_high, "bounds_high")
        if np.any(hi < lo) or np.any((hi == lo) & (v != 0)):
            raise GeometryError(
                f"bounds_low must be < bounds_high on every axis with motion, got {lo} and {hi}"
            )
        object.__setattr__(self, "velocity", v)
        object.__setattr__(self, "bounds_low", lo)
        object.__setattr__(self, "bounds_high", hi)

    def check_start(self, start: np.ndarray) -> None:
        if np.any(start < self.bounds_low - 1e-12) or np.any(start > self.bounds_high + 1e-12):
            raise GeometryError(
                f"the start centre {start} lies outside the bounds "
                f"[{self.bounds_low}, {self.bounds_high}]"
            )

    def _unfold(self, t: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        span = self.bounds_high - self.bounds_low
        safe = np.where(span > 0, span, 1.0)
        u = np.mod(start - self.bounds_low + t[..., None] * self.velocity, 2.0 * safe)
        return u, safe

    def center_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Triangle wave of the module docstring, per axis: (..., 3) [m]."""
        u, span = self._unfold(t, start)
        x = self.bounds_low + np.where(u <= span, u, 2.0 * span - u)
        return np.where(self.velocity != 0, x, np.broadcast_to(start, x.shape))

    def center_velocity_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """``velocity`` with each component's sign flipped on the return legs: (..., 3) [m/s]."""
        u, span = self._unfold(t, start)
        return np.where(u < span, 1.0, -1.0) * self.velocity

    @property
    def max_speed(self) -> float:
        """|velocity| [m/s] (reflections keep the speed)."""
        return float(np.linalg.norm(self.velocity))


@dataclass(frozen=True, eq=False)
class Patrol(MotionModel):
    """Back and forth along the polyline ``points`` (K >= 2, absolute [m]) at ``speed`` [m/s]."""

    points: np.ndarray
    speed: float

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
            raise GeometryError(f"points must be a finite (K >= 2, 3) array, got shape {pts.shape}")
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(seg <= 0):
            raise GeometryError("consecutive patrol points must differ")
        speed = float(self.speed)
        if not (np.isfinite(speed) and speed > 0):
            raise GeometryError(f"speed must be a positive finite number, got {self.speed!r}")
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "_cum", np.concatenate([[0.0], np.cumsum(seg)]))

    @property
    def length(self) -> float:
        """Length of the polyline [m]."""
        return float(self._cum[-1])

    @property
    def period(self) -> float:
        """Time of one round trip [s]."""
        return 2.0 * self.length / self.speed

    def check_start(self, start: np.ndarray) -> None:
        if not np.allclose(start, self.points[0], atol=1e-9):
            raise GeometryError(
                f"a patrolling shape must start at points[0] = {self.points[0]}, got {start}"
            )

    def _arc(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        total = self.length
        s = np.mod(self.speed * t, 2.0 * total)
        forward = s < total
        s = np.where(forward, s, 2.0 * total - s)
        seg = np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, len(self._cum) - 2)
        return s, seg, forward

    def center_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Point at arc length ``speed * t`` along the polyline, there and back: (..., 3) [m]."""
        s, seg, _ = self._arc(t)
        a, b = self.points[seg], self.points[seg + 1]
        w = (s - self._cum[seg]) / (self._cum[seg + 1] - self._cum[seg])
        return a + w[..., None] * (b - a)

    def center_velocity_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """``speed`` along the current segment, forward or back: (..., 3) [m/s]."""
        _, seg, forward = self._arc(t)
        d = self.points[seg + 1] - self.points[seg]
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        return np.where(forward, 1.0, -1.0)[..., None] * self.speed * d

    @property
    def max_speed(self) -> float:
        """``speed`` [m/s]."""
        return self.speed


class MovingObstacle:
    """A ``Sphere`` or ``Box`` (its geometry at t = 0) moved by a ``MotionModel``."""

    __slots__ = ("_motion", "_shape")

    def __init__(self, shape: Primitive, motion: MotionModel | None = None) -> None:
        if not isinstance(shape, Primitive):
            raise GeometryError(f"shape must be a Sphere or a Box, got {type(shape).__name__}")
        motion = Static() if motion is None else motion
        if not isinstance(motion, MotionModel):
            raise GeometryError(f"motion must be a MotionModel, got {type(motion).__name__}")
        motion.check_start(shape.center)
        self._shape = shape
        self._motion = motion

    @property
    def shape(self) -> Primitive:
        """The geometry at t = 0 (read-only: checkers cache obstacles by identity)."""
        return self._shape

    @property
    def motion(self) -> MotionModel:
        """The motion model (read-only)."""
        return self._motion

    def position_at(self, t: object) -> np.ndarray:
        """Centre at time t (float or (...,)) [s] -> (..., 3) [m]."""
        return self.motion.center_at(_times(t), self.shape.center)

    def velocity_at(self, t: object) -> np.ndarray:
        """Velocity of the centre at time t (float or (...,)) [s] -> (..., 3) [m/s]."""
        return self.motion.center_velocity_at(_times(t), self.shape.center)

    def state_at(self, t: float) -> Primitive:
        """The shape translated to where it is at time ``t`` [s] (boxes never rotate)."""
        t_arr = _times(t)
        if t_arr.shape != ():
            raise GeometryError(f"state_at takes one time, got shape {t_arr.shape}")
        return self.shape.moved_to(self.position_at(t_arr))

    predict = state_at

    @property
    def max_speed(self) -> float:
        """Upper bound of the obstacle's speed [m/s]."""
        return self.motion.max_speed

    def __repr__(self) -> str:
        return f"MovingObstacle({self.shape!r}, {self.motion!r})"


Obstacle = Primitive | MovingObstacle
"""What the collision queries accept: a static primitive or a ``MovingObstacle``."""


def random_obstacles(
    rng: np.random.Generator,
    n: int,
    bounds_low: Sequence[float],
    bounds_high: Sequence[float],
    size_range: tuple[float, float] = (0.2, 1.5),
    max_speed: float = 0.3,
    kinds: Sequence[str] = ("static", "constant_velocity", "patrol"),
) -> list[MovingObstacle]:
    """``n`` random obstacles inside [bounds_low, bounds_high] [m], reproducible from ``rng``.

    Sizes are uniform in ``size_range`` [m] (shapes from ``primitives.random_shape``); speeds
    are uniform in [0.2, 1] * ``max_speed`` [m/s];
    the motion kind is drawn uniformly from ``kinds``.
    """
    lo = vec3(bounds_low, "bounds_low")
    hi = vec3(bounds_high, "bounds_high")
    if np.any(hi <= lo):
        raise GeometryError(f"bounds_low must be < bounds_high, got {lo} and {hi}")
    allowed = {"static", "constant_velocity", "patrol"}
    if not kinds or not set(kinds) <= allowed:
        raise GeometryError(f"kinds must be a non-empty subset of {sorted(allowed)}, got {kinds}")
    out = []
    for _ in range(int(n)):
        size = rng.uniform(*size_range)
        center = rng.uniform(lo, hi)
        shape = random_shape(rng, center, size)
        kind = kinds[int(rng.integers(len(kinds)))]
        speed = rng.uniform(0.2, 1.0) * max_speed
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        motion: MotionModel
        if kind == "static" or speed == 0:
            motion = Static()
        elif kind == "constant_velocity":
            motion = ConstantVelocity(speed * direction, lo, hi)
        else:
            end = rng.uniform(lo, hi)
            motion = Patrol(np.stack([center, end]), speed)
        out.append(MovingObstacle(shape, motion))
    return out


def random_workspace_shapes(rng: np.random.Generator, arm: RedArm, n: int,
                            size_range: tuple[float, float] = (0.2, 1.5),
                            spread: float = 0.8) -> list[Primitive]:
    """``n`` static shapes (``random_shape``, sizes uniform in ``size_range`` [m]) centred near
    the arm: at the origin of a random DH frame {1}..{5} of a random in-range configuration,
    plus Gaussian noise of std ``spread`` [m], reflected above the floor (so the shapes crowd
    the space the arm sweeps)."""
    frames = arm.link_poses(rng.uniform(arm.lower, arm.upper, (n, 6)))
    centers = frames[np.arange(n), rng.integers(1, 6, n), :3, 3]
    centers = centers + rng.normal(scale=spread, size=(n, 3))
    centers[:, 2] = np.abs(centers[:, 2])
    return [random_shape(rng, c, rng.uniform(*size_range)) for c in centers]
