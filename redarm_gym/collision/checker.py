"""``CollisionChecker``: batched collision and signed clearance of the arm among obstacles.

Every query includes the floor (z = 0, links not in ``spec.FLOOR_EXCLUDED``), the optional
workspace walls and self-collision (capsule pairs of links not in
``spec.SELF_COLLISION_EXCLUDED``). Obstacles are ``Sphere``/``Box`` (static) or
``MovingObstacle`` (then ``times`` is required). A configuration is in collision when some pair
of primitives is closer than ``margin`` [m]: ``clearance = min pair distance - margin`` and
``in_collision = clearance < 0``. The obstacle pairs go through the AABB hierarchy of
``bvh``/``kernel`` unless ``use_hierarchy=False`` (brute force, for comparisons).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import numba
import numpy as np

from redarm_gym.collision import flat, kernel
from redarm_gym.collision.arm_geometry import arm_geometry
from redarm_gym.collision.bvh import build_tree
from redarm_gym.collision.edge import EdgeBound, bisect_segment, segment_ends, segment_times
from redarm_gym.collision.errors import CollisionQueryError
from redarm_gym.collision.kernel import ArmArrays, ObstacleArrays
from redarm_gym.collision.obstacles import MovingObstacle, Obstacle
from redarm_gym.collision.primitives import Primitive, Sphere
from redarm_gym.robot import RedArm
from redarm_gym.robot.kinematics import DH_TABLE
from redarm_gym.robot.validation import as_batch

_CACHE_SIZE = 64  # packed obstacle sequences kept (a planning benchmark's problems, a policy's
# recent sets): packing one costs more than many queries of it
_CHUNK = 65_536  # configurations per kernel call when obstacles move per configuration
_F64 = np.dtype(np.float64)


def _is_one_config(q: object) -> bool:
    """True for the common single-configuration input: a contiguous float64 (6,) array."""
    return type(q) is np.ndarray and q.shape == (6,) and q.strides == (8,) and q.dtype == _F64


def _is_float6(q: object) -> bool:
    """True for a float64 (6,) array, any strides (what the compiled one-configuration query
    takes)."""
    return type(q) is np.ndarray and q.dtype is _F64 and q.shape == (6,)


def _entry_point(dispatcher: Any, *args: object) -> Callable[..., Any]:
    """The compiled entry of ``dispatcher`` for the types of ``args``: calling it skips numba's
    per-call type dispatch; it must only get arguments of exactly these types."""
    return dispatcher.compile(tuple(numba.typeof(a) for a in args))


def _as_configs(q: object) -> tuple[np.ndarray, tuple[int, ...]]:
    """``robot.validation.as_batch`` (Q as (N, 6), batch shape), raising CollisionQueryError."""
    try:
        return as_batch(q, "Q")
    except ValueError as err:
        raise CollisionQueryError(str(err)) from None


def _walls(workspace: tuple[object, object] | None) -> np.ndarray:
    """Workspace walls (2, 3) = (low, high) [m]; +-inf entries mean no wall on that side."""
    if workspace is None:
        return np.array([[-np.inf] * 3, [np.inf] * 3])
    try:
        walls = np.array([np.broadcast_to(np.asarray(w, dtype=np.float64), (3,))
                          for w in workspace])
    except (ValueError, TypeError):
        walls = np.empty(0)
    if walls.shape != (2, 3) or np.isnan(walls).any() or not np.all(walls[0] < walls[1]):
        raise CollisionQueryError(
            f"workspace must be (low, high), two 3-vectors with low < high [m], got {workspace!r}"
        )
    return walls


class _Packed:
    """Obstacle arrays for the kernel; the geometry that does not move is built once."""

    __slots__ = ("arrays", "bound", "center0", "moving", "obstacles", "v_max")

    def __init__(self, obstacles: tuple[Obstacle, ...]) -> None:
        m = len(obstacles)
        self.obstacles = obstacles  # keeps the objects alive: the cache key is their ids
        kind = np.empty(m, dtype=np.int64)
        self.center0 = np.empty((1, m, 3))  # centres at t = 0 (K = 1 time)
        rot = np.zeros((m, 3, 3))
        half = np.zeros((m, 3))
        ext = np.empty((m, 3))
        self.moving: list[int] = []
        for i, ob in enumerate(obstacles):
            if isinstance(ob, MovingObstacle):
                self.moving.append(i)
                shape = ob.shape
            elif isinstance(ob, Primitive):
                shape = ob
            else:
                raise CollisionQueryError(
                    f"obstacle {i} must be a Sphere, Box or MovingObstacle, got {type(ob).__name__}"
                )
            self.center0[0, i] = shape.center
            if isinstance(shape, Sphere):
                kind[i] = kernel.SPHERE
                half[i, 0] = shape.radius
                ext[i] = shape.radius
                rot[i] = np.eye(3)
            else:
                kind[i] = kernel.BOX
                half[i] = shape.half_extents
                rot[i] = shape.rotation
                ext[i] = np.abs(shape.rotation) @ shape.half_extents
        child, prim = build_tree(self.center0[0])
        self.arrays = ObstacleArrays(kind=kind, rot=rot, half=half, ext=ext, tree_child=child,
                                     tree_prim=prim)
        self.v_max = max((obstacles[i].max_speed for i in self.moving), default=0.0)
        # the compiled single-configuration calls with everything but q bound (the checker's
        # ``_bind``): (MODE_ANY query, MODE_MIN query, edge)
        self.bound: tuple[Callable[..., Any], ...] | None = None

    def times(self, times: object, batch: tuple[int, ...]) -> np.ndarray | None:
        """Validated times: None (nothing moves), a 0-d array, or one time per configuration."""
        if not self.moving:
            return None
        if times is None:
            raise CollisionQueryError(
                "times is required with MovingObstacle obstacles (a float or one per configuration)"
            )
        t = np.asarray(times, dtype=np.float64)
        if not np.isfinite(t).all():
            raise CollisionQueryError("times contains NaN or inf values")
        if t.ndim != 0 and t.shape != batch:
            raise CollisionQueryError(
                f"times must be a float or have the batch shape {batch}, got shape {t.shape}"
            )
        return t.reshape(-1) if t.ndim else t

    def centers(self, t: np.ndarray | None) -> np.ndarray:
        """Obstacle centres (K, M, 3) at times ``t``: K = 1 for None or one time, else len(t)."""
        if t is None:
            return self.center0
        out = np.repeat(self.center0, t.size, axis=0)
        for i in self.moving:
            out[:, i] = self.obstacles[i].position_at(t.reshape(-1))
        return out


class CollisionChecker:
    """Collision queries of ``arm`` among obstacles, the floor and itself.

    ``margin`` [m] >= 0 inflates every pair: a pair closer than ``margin`` counts as colliding.
    ``workspace`` = (low, high) [m] (optional, entries may be +-inf) adds walls: every moving link
    must stay inside that axis-aligned box (signed distance to its faces, like the floor).
    ``n_checks`` counts the configurations evaluated; ``n_primitive_tests`` the exact
    capsule-obstacle tests and ``n_box_tests`` the node-pair box tests of the hierarchy.

    The packed arrays of the last few obstacle sequences are kept, keyed by the identity of
    their elements (the checker holds them, so an identity is never reused while cached):
    obstacles are immutable, and a list changed in place gives another key.
    """

    def __init__(self, arm: RedArm | None = None, margin: float = 0.0,
                 use_hierarchy: bool = True,
                 workspace: tuple[object, object] | None = None) -> None:
        margin = float(margin)
        if not (np.isfinite(margin) and margin >= 0.0):
            raise CollisionQueryError(f"margin must be a finite number >= 0 [m], got {margin!r}")
        self.workspace = _walls(workspace)
        self.arm = RedArm() if arm is None else arm
        self.margin = margin
        self.use_hierarchy = bool(use_hierarchy)
        self.geometry = arm_geometry()
        g = self.geometry
        world = self.capsules_in_world(self.arm.q_home)
        child, prim = build_tree(0.5 * (world[:, :3] + world[:, 3:]))
        self.arm_arrays = ArmArrays(dh=DH_TABLE, cap_link=g.link, cap_local=g.local,
                                    cap_r=g.radius, floor_caps=g.floor_capsules,
                                    self_pairs=g.self_pairs, tree_child=child, tree_prim=prim,
                                    walls=self.workspace)
        self._cache: dict[tuple[int, ...], _Packed] = {}
        self._last: tuple[tuple[Obstacle, ...], _Packed] | None = None  # a tuple is immutable
        self._counters = np.zeros(2, dtype=np.int64)
        self.n_checks = 0
        self.edge_bound = EdgeBound.for_limits(self.arm.lower, self.arm.upper)

    # -- counters ----------------------------------------------------------------------------
    @property
    def n_primitive_tests(self) -> int:
        """Exact capsule-obstacle tests run so far (the hierarchy's accurate stage)."""
        return int(self._counters[0])

    @property
    def n_box_tests(self) -> int:
        """Node-pair AABB tests run so far (the hierarchy's preliminary stage)."""
        return int(self._counters[1])

    # -- geometry ----------------------------------------------------------------------------
    def capsules_in_world(self, q: object) -> np.ndarray:
        """World capsule segments (..., C, 6) = (p0, p1) [m] for configurations (..., 6)."""
        q2d, batch = _as_configs(q)
        return self.geometry.capsules_in_world(q2d).reshape((*batch, self.geometry.n_capsules, 6))

    # -- queries -----------------------------------------------------------------------------
    def _packed(self, obstacles: Sequence[Obstacle]) -> _Packed:
        last = self._last
        if last is not None and obstacles is last[0]:  # the same tuple object as last time
            return last[1]
        if type(obstacles) is list:  # the common case first
            packed = self._cache.get(tuple(map(id, obstacles)))
            if packed is not None:
                return packed
        kind = type(obstacles)
        if kind is not list and kind is not tuple:
            if isinstance(obstacles, Primitive | MovingObstacle):
                raise CollisionQueryError(
                    "obstacles must be a sequence of obstacles, not one obstacle")
            obstacles = tuple(obstacles)
        key = tuple(map(id, obstacles))
        packed = self._cache.get(key)
        if packed is None:
            packed = _Packed(tuple(obstacles))
            if len(self._cache) >= _CACHE_SIZE:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = packed
        if kind is tuple:
            self._last = (obstacles, packed)
        return packed

    def _bind(self, packed: _Packed) -> tuple[Callable[..., Any], ...]:
        """``packed.bound``: the compiled single-configuration entries (``_entry_point``) with
        every argument but the configuration(s) bound; the queries read the flat buffers of
        ``flat.pack``."""
        if packed.bound is None:
            b = self.edge_bound
            common = (self.arm_arrays, packed.arrays)
            tail = (self.use_hierarchy, self._counters)
            edge = (b.weights, b.lower, b.upper, b.resolution, b.max_samples, *common,
                    packed.center0[0], self.margin, *tail)
            q = np.zeros(6)
            buffers = flat.pack(*common, packed.center0, self.margin, self.use_hierarchy)
            query_entry = _entry_point(flat.query_flat, *buffers, kernel.MODE_ANY,
                                       self._counters, np.zeros(12)[::2])  # any strides
            packed.bound = (partial(query_entry, *buffers, kernel.MODE_ANY, self._counters),
                            partial(query_entry, *buffers, kernel.MODE_MIN, self._counters),
                            partial(_entry_point(kernel.edge_one, *edge, q, q), *edge))
        return packed.bound

    def _query_one(self, q: np.ndarray, obstacles: Sequence[Obstacle],
                   mode: int) -> float | None:
        """One float64 (6,) configuration (``_is_float6``) compiled, or None when obstacles
        move (then ``_run`` answers)."""
        packed = self._packed(obstacles)
        if packed.moving:
            return None
        value = (packed.bound or self._bind(packed))[mode](q)
        if value != value:  # the kernel's answer to a NaN or inf entry
            raise CollisionQueryError("Q contains NaN or inf values")
        self.n_checks += 1
        return value

    def _run(self, q: object, obstacles: Sequence[Obstacle], times: object,
             mode: int) -> tuple[np.ndarray, tuple[int, ...]]:
        q2d, batch = _as_configs(q)
        packed = self._packed(obstacles)
        t = packed.times(times, batch)
        n = q2d.shape[0]
        out = np.empty(n)
        step = n if t is None or t.ndim == 0 else _CHUNK  # per-config centres: bounded memory
        for i in range(0, n, max(step, 1)):
            j = min(i + step, n)
            centers = packed.centers(t if t is None or t.ndim == 0 else t[i:j])
            kernel.query_kernel(q2d[i:j], self.arm_arrays, packed.arrays, centers, self.margin,
                                mode, self.use_hierarchy, out[i:j], self._counters)
        self.n_checks += n
        return out, batch

    def in_collision(self, Q: object, obstacles: Sequence[Obstacle] = (),
                     times: object = None) -> np.ndarray:
        """True where a configuration of Q (..., 6) collides (obstacles, floor, itself)."""
        if _is_float6(Q):
            value = self._query_one(Q, obstacles, kernel.MODE_ANY)
            if value is not None:
                return np.array(value > 0.5)
        out, batch = self._run(Q, obstacles, times, kernel.MODE_ANY)
        return (out > 0.5).reshape(batch)

    def clearance(self, Q: object, obstacles: Sequence[Obstacle] = (),
                  times: object = None) -> np.ndarray:
        """Signed clearance [m] of Q (..., 6): min pair distance minus margin (< 0 = collision)."""
        if _is_float6(Q):
            value = self._query_one(Q, obstacles, kernel.MODE_MIN)
            if value is not None:
                return np.array(value)
        out, batch = self._run(Q, obstacles, times, kernel.MODE_MIN)
        return out.reshape(batch)

    def edge_in_collision(self, q_a: object, q_b: object,
                          obstacles: Sequence[Obstacle] = (),
                          times: tuple[float, float] | None = None) -> bool:
        """Conservative check of the straight joint-space segment q_a -> q_b (see ``edge``).

        False only if the whole segment is proven free; ``times`` = (t_a, t_b) [s] places moving
        obstacles at a time linear along the segment.
        """
        packed = self._packed(obstacles)
        if not packed.moving and _is_one_config(q_a) and _is_one_config(q_b):
            status, samples = (packed.bound or self._bind(packed))[2](q_a, q_b)
            if status == kernel.EDGE_NOT_FINITE:
                raise CollisionQueryError("q_a or q_b contains NaN or inf values")
            if status != kernel.EDGE_BEYOND_LIMITS:
                self.n_checks += samples
                return bool(status)
        return self._edge(segment_ends(q_a, q_b), packed, times, compiled=True)

    def _edge(self, ends: np.ndarray, packed: _Packed, times: object, compiled: bool) -> bool:
        """``edge_in_collision`` of validated ends (2, 6): compiled and depth first among
        static obstacles (unless ``compiled=False``), else ``edge.bisect_segment``."""
        bound = self.edge_bound
        qa, qb = ends[0], ends[1]
        weights = bound.weights_for(ends)
        if compiled and not packed.moving:
            hit, samples = kernel.edge_kernel(qa, qb, weights, bound.resolution,
                                              bound.max_samples, self.arm_arrays, packed.arrays,
                                              packed.center0[0], self.margin,
                                              self.use_hierarchy, self._counters)
            self.n_checks += samples
            return bool(hit)
        if times is None:
            if packed.moving:
                raise CollisionQueryError("times=(t_a, t_b) is required with MovingObstacle")
            t_a = t_b = 0.0
        else:
            t_a, t_b = segment_times(times)
        lipschitz = float(weights @ np.abs(qb - qa)) + packed.v_max * abs(t_b - t_a)
        moving = bool(packed.moving)

        def clearance(s: np.ndarray) -> np.ndarray:
            q = qa + s[:, None] * (qb - qa)
            return self.clearance(q, packed.obstacles,
                                  times=t_a + s * (t_b - t_a) if moving else None)

        return bisect_segment(clearance, lipschitz, bound.resolution, bound.max_samples)

    def edges_in_collision(self, Q_a: object, Q_b: object,
                           obstacles: Sequence[Obstacle] = (),
                           times: object = None) -> np.ndarray:
        """``edge_in_collision`` for each pair of rows of Q_a, Q_b (N, 6) -> bool (N,).

        With static obstacles the whole batch runs compiled in one call; with moving ones
        ``times`` (N, 2) gives (t_a, t_b) per edge.
        """
        qa, qb = np.asarray(Q_a, dtype=np.float64), np.asarray(Q_b, dtype=np.float64)
        if qa.ndim != 2 or qa.shape[1] != 6 or qb.shape != qa.shape:
            raise CollisionQueryError(
                f"Q_a and Q_b must have the same shape (N, 6), got {qa.shape} and {qb.shape}"
            )
        if not (np.isfinite(qa).all() and np.isfinite(qb).all()):
            raise CollisionQueryError("Q_a or Q_b contains NaN or inf values")
        packed = self._packed(obstacles)
        if packed.moving:
            tt = np.asarray(times, dtype=np.float64) if times is not None else None
            if tt is None or tt.shape != (qa.shape[0], 2):
                raise CollisionQueryError(
                    f"times must have shape ({qa.shape[0]}, 2) with MovingObstacle obstacles"
                )
            return np.array([self.edge_in_collision(a, b, packed.obstacles, times=(t[0], t[1]))
                             for a, b, t in zip(qa, qb, tt, strict=True)], dtype=bool)
        bound = self.edge_bound
        weights = bound.weights_for(np.concatenate([qa, qb])) if qa.size else bound.weights
        out = np.empty(qa.shape[0], dtype=np.bool_)
        self.n_checks += kernel.edges_kernel(
            np.ascontiguousarray(qa), np.ascontiguousarray(qb), weights, bound.resolution,
            bound.max_samples, self.arm_arrays, packed.arrays, packed.center0[0], self.margin,
            self.use_hierarchy, self._counters, out)
        return out
