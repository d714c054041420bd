"""The obstacles' future as the controller sees it: known motion (the oracle) or reachable sets.

Both kinds answer the same space-time queries for the follower and the safety filter: for
configurations ``Q`` (n, 6) at absolute times ``times`` [s], collision and clearance against
the obstacles as they will be (``in_collision``, ``clearance``, ``first_collision``), and static
obstacle sets for the planners (``snapshots``, ``dense_sweep``).

- ``KnownMotion``: the env's obstacles with their motion models, so the queries are the
  checker's own space-time queries (``privileged=True``: the true future).
- ``ReachableSets``: obstacles observed at time t_o at position p [m] with velocity v [m/s],
  covered by a sphere of radius r [m] (a sphere's radius; a box's half-diagonal when the tier
  does not say boxes are axis-aligned, since the observation carries no orientation; else the
  box itself) plus ``tolerance``, moving with speed at most
  ``v_max`` and acceleration at most ``a_max`` (``ObstacleBounds``). At tau = t - t_o >= 0 such
  an obstacle lies inside both balls B(p + v tau, r + a_max tau^2 / 2) and B(p, r + d(tau)),
  where d(tau) = integral over [0, tau] of min(|v| + a_max s, v_max) ds bounds the distance
  travelled (its speed grows by at most a_max per second and never exceeds v_max); over an
  interval [tau_a, tau_b] inside both B(p + v (tau_a + tau_b) / 2, r + a_max tau_b^2 / 2
  + |v| (tau_b - tau_a) / 2) and B(p, r + d(tau_b)). ``ReachableSets`` covers each slice of
  time [e_j - ``substep``, e_(j+1)] (edges e_j from the observation time, ``slice_edges``) by
  both balls for each obstacle: its observed shape moved to each ball's centre and grown by the
  ball's radius (their Minkowski sum: clearance = the shape's clearance minus the growth,
  ``redarm_gym.collision.grown``). The obstacle lies in both covers, so its clearance is at
  least the larger of the two; a query at tau is answered from the covers of tau's slice. So
  every query is conservative for every obstacle motion within the bounds, at the queried
  instant and over the ``substep`` before it. The static sets handed to the planners
  (``snapshots``, ``dense_sweep``) are spheres and boxes that contain the smaller of each
  obstacle's two balls' covers (``reach``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from planners.errors import PlannerParameterError
from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.collision.grown import GrownObstacles, grown_clearance

SWEEP_SLICE = 0.5  # [s] slices of a predicted dense sweep
_DECIDES_SIGN = 1e-9  # [m] ceiling of a clearance only compared with 0 (``grown_clearance``)


@dataclass(frozen=True)
class ObstacleBounds:
    """Bounds on every obstacle's motion: ``max_speed`` [m/s], ``max_acceleration`` [m/s^2]
    (math.inf: unbounded)."""

    max_speed: float
    max_acceleration: float

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_acceleration"):
            v = float(getattr(self, name))
            if math.isnan(v) or v < 0.0:
                raise PlannerParameterError(f"{name} must be >= 0 (math.inf: unbounded), got {v!r}")
            object.__setattr__(self, name, v)

    @property
    def bounded(self) -> bool:
        """Whether either bound is finite (else nothing is known of the future)."""
        return math.isfinite(self.max_speed) or math.isfinite(self.max_acceleration)


def travel_bound(speed: np.ndarray, tau: np.ndarray, bounds: ObstacleBounds) -> np.ndarray:
    """The farthest [m] an obstacle moving at ``speed`` [m/s] now can be from here ``tau``
    [s] later (arrays, broadcast): the integral over [0, tau] of min(speed + a_max s, v_max)
    ds (inf where unbounded)."""
    a, v_max = bounds.max_acceleration, bounds.max_speed
    speed, tau = np.broadcast_arrays(np.minimum(np.asarray(speed, dtype=np.float64), v_max),
                                     np.maximum(np.asarray(tau, dtype=np.float64), 0.0))
    if math.isinf(a):
        return v_max * tau if math.isfinite(v_max) else np.where(tau > 0.0, np.inf, 0.0)
    # speeding up at a_max for ``ramp`` seconds, then at the reached speed
    ramp = np.minimum(tau, (v_max - speed) / a) if a > 0.0 else np.zeros_like(tau)
    return speed * ramp + a * ramp * ramp / 2.0 + (speed + a * ramp) * (tau - ramp)


def slice_edges(fine_step: float, fine_until: float, coarse_step: float, until: float
                ) -> np.ndarray:
    """Slice edges [s] from 0: every ``fine_step`` up to ``fine_until``, then every
    ``coarse_step``, up to at least ``until``."""
    fine = np.arange(0.0, fine_until + 1e-9, fine_step)
    start = fine[-1]
    n = max(1, int(np.ceil((until - start) / coarse_step)) + 1)
    return np.concatenate([fine, start + coarse_step * np.arange(1, n + 1)])


class KnownMotion:
    """The obstacles with their motion models: the checker's space-time queries (the oracle)."""

    def __init__(self, obstacles: Sequence[Any]) -> None:
        self.obstacles = tuple(obstacles)

    def in_collision(self, checker: CollisionChecker, Q: np.ndarray, times: Any) -> np.ndarray:
        """``checker.in_collision`` of ``Q`` at ``times`` [s]."""
        return checker.in_collision(Q, self.obstacles, times=times)

    def clearance(self, checker: CollisionChecker, Q: np.ndarray, times: Any,
                  ceiling: Any = None) -> np.ndarray:
        """``checker.clearance`` [m] of ``Q`` at ``times`` [s] (exact: ``ceiling``, which
        would let values above it go untold, is not needed)."""
        return checker.clearance(Q, self.obstacles, times=times)

    def first_collision(self, checker: CollisionChecker, Q: np.ndarray, times: np.ndarray
                        ) -> int | None:
        """Index of the first colliding row of ``Q`` (times ascending), or None."""
        hit = self.in_collision(checker, Q, times)
        return int(np.argmax(hit)) if np.any(hit) else None

    def likely_clearance(self, checker: CollisionChecker, Q: np.ndarray, times: Any
                         ) -> np.ndarray:
        """The most likely clearance [m] at each configuration's time: the true one."""
        return self.clearance(checker, Q, times)

    def snapshots(self, now: float, offsets: Sequence[float]) -> tuple:
        """Static copies of each obstacle ``offsets`` [s] after ``now`` (one if it is still)."""
        shapes = []
        for o in self.obstacles:
            if float(getattr(o, "max_speed", 0.0)) == 0.0:
                shapes.append(o.state_at(now))
            else:
                shapes.extend(o.state_at(now + float(s)) for s in offsets)
        return tuple(shapes)

    def nominal(self, now: float, offsets: Sequence[float]) -> tuple:
        """Where each moving obstacle will be ``offsets`` [s] after ``now`` (its true future)."""
        return tuple(o.state_at(now + float(s)) for o in self.obstacles
                     if float(getattr(o, "max_speed", 0.0)) > 0.0 for s in offsets)

    def dense_sweep(self, now: float, duration: float) -> tuple:
        """Static copies of each obstacle over ``duration`` [s] from ``now``, consecutive copies
        overlapping."""
        shapes = []
        for o in self.obstacles:
            speed = float(getattr(o, "max_speed", 0.0))
            if speed == 0.0:
                shapes.append(o.state_at(now))
                continue
            shape = o.shape
            size = shape.radius if isinstance(shape, Sphere) else float(np.min(shape.half_extents))
            n = int(np.ceil(speed * duration / size)) + 1
            shapes.extend(o.state_at(now + float(s)) for s in np.linspace(0.0, duration, n))
        return tuple(shapes)


class ReachableSets:
    """Observed obstacles and the shapes that cover where they can be (module docstring).

    ``centers`` (M, 3) [m] and ``velocities`` (M, 3) [m/s] observed at ``observed_at`` [s];
    ``radii`` (M,) [m]: of spheres covering each obstacle (observation tolerance included).
    ``half_extents`` (M, 3) [m], optional: rows that are finite describe axis-aligned boxes
    (tolerance included) whose covers are the box grown by a ball (for the planners' static
    sets: grown by the same amount on every axis, which contains it); the other obstacles are
    covered by spheres.
    """

    def __init__(self, centers: np.ndarray, velocities: np.ndarray, radii: np.ndarray,
                 observed_at: float, bounds: ObstacleBounds, edges: np.ndarray,
                 substep: float, half_extents: np.ndarray | None = None) -> None:
        self.centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
        self.velocities = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
        self.radii = np.asarray(radii, dtype=np.float64).reshape(-1)
        m = len(self.radii)
        self.half_extents = (np.full((m, 3), np.nan) if half_extents is None
                             else np.asarray(half_extents, dtype=np.float64).reshape(m, 3))
        self.is_box = np.all(np.isfinite(self.half_extents), axis=1)
        self.speeds = np.linalg.norm(self.velocities, axis=1)
        self.observed_at = float(observed_at)
        self.bounds = bounds
        self.edges = np.asarray(edges, dtype=np.float64)
        self.substep = float(substep)
        self._geometry = GrownObstacles.of(self.radii, self.half_extents, self.is_box)
        self._table: tuple[np.ndarray, np.ndarray] | None = None

    # -- reachable sets ----------------------------------------------------------------------
    def reach(self, tau_a: float, tau_b: float) -> tuple[np.ndarray, np.ndarray]:
        """Centres (M, 3) [m] and growths (M,) [m] of the covers of each obstacle over
        [tau_a, tau_b] [s] after the observation (its observed shape grown by that much; inf:
        unbounded)."""
        if tau_b <= 0.0:
            return self.centers, np.zeros(len(self.radii))
        a = self.bounds.max_acceleration
        drift = a * tau_b * tau_b / 2.0 + self.speeds * (tau_b - tau_a) / 2.0
        still = travel_bound(self.speeds, tau_b, self.bounds)
        use_drift = drift <= still
        centers = np.where(use_drift[:, None],
                           self.centers + self.velocities * (0.5 * (tau_a + tau_b)),
                           self.centers)
        return centers, np.where(use_drift, drift, still)

    def _cover(self, tau_a: float, tau_b: float) -> tuple | None:
        centers, growth = self.reach(tau_a, tau_b)
        if not np.all(np.isfinite(growth)):
            return None  # somewhere unbounded: everything may be hit
        return tuple(Box(center=c, half_extents=h + g) if box else Sphere(center=c, radius=r + g)
                     for c, g, r, h, box in zip(centers, growth, self.radii, self.half_extents,
                                                self.is_box, strict=True))

    def _slices(self, times: Any, n: int) -> np.ndarray:
        tau = np.broadcast_to(np.asarray(times, dtype=np.float64) - self.observed_at, (n,))
        while tau.max(initial=0.0) >= self.edges[-1]:
            step = self.edges[-1] - self.edges[-2]
            self.edges = np.append(self.edges, self.edges[-1] + step * np.arange(1, 9))
        return np.maximum(np.searchsorted(self.edges, tau, side="right") - 1, 0)

    # -- space-time queries ------------------------------------------------------------------
    def _slice_table(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres (S, M, 2, 3) [m] and growths (S, M, 2) [m] of the two covers of every slice
        and obstacle: the drift ball, then the speed ball (the obstacle lies in both)."""
        s = len(self.edges) - 1
        if self._table is None or len(self._table[1]) != s:
            lo = np.maximum(self.edges[:-1] - self.substep, 0.0)[:, None]
            hi = self.edges[1:, None]
            a = self.bounds.max_acceleration
            drift = a * hi * hi / 2.0 + self.speeds[None] * (hi - lo) / 2.0
            moved = self.centers[None] + self.velocities[None] * (0.5 * (lo + hi))[..., None]
            still = np.broadcast_to(self.centers[None], moved.shape)
            centers = np.stack([moved, still], axis=2)
            growth = np.stack([drift, travel_bound(self.speeds[None], hi, self.bounds)], axis=2)
            self._table = (np.ascontiguousarray(centers), np.ascontiguousarray(growth))
        return self._table

    def slice_cover(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """Centres (M, 2, 3) [m] and growths (M, 2) [m] of slice j's two covers of each
        obstacle (drift ball, speed ball): each observed shape (``observed``) at a centre,
        grown by a ball of that growth; the obstacle lies in both."""
        self._slices(self.edges[j + 1], 1)  # extends the edges when j lies beyond them
        centers, growth = self._slice_table()
        return centers[j], growth[j]

    def observed(self) -> tuple:
        """The observed shapes (tolerance included) at their observed centres."""
        return self._cover(0.0, 0.0) or ()

    def clearance(self, checker: CollisionChecker, Q: np.ndarray, times: Any,
                  ceiling: Any = None) -> np.ndarray:
        """A lower bound [m] of each configuration's clearance at its time [s]: against the
        covers of its time's slice, each observed shape grown by a ball, the farther of each
        obstacle's two covers counting (``grown_clearance``; ``ceiling`` [m], per
        configuration or one: values above it are not told apart, see there)."""
        q = np.asarray(Q, dtype=np.float64)
        flat = q.reshape(-1, 6)
        slices = self._slices(times, len(flat))
        centers, growth = self._slice_table()
        out = grown_clearance(checker, flat, self._geometry, centers, growth, slices, ceiling)
        return out.reshape(q.shape[:-1])

    def likely_clearance(self, checker: CollisionChecker, Q: np.ndarray, times: Any
                         ) -> np.ndarray:
        """Clearance [m] of each configuration at its time [s] from the observed shapes moved
        on at their observed velocities (a guess, not a bound: for choosing among actions
        when no action is predicted safe)."""
        q = np.asarray(Q, dtype=np.float64)
        flat = q.reshape(-1, 6)
        tau, slot = np.unique(np.broadcast_to(np.asarray(times, dtype=np.float64)
                                              - self.observed_at, (len(flat),)),
                              return_inverse=True)
        centers = self.centers[None] + self.velocities[None] * tau[:, None, None]
        growth = np.zeros(centers.shape[:2])
        out = grown_clearance(checker, flat, self._geometry, centers, growth, slot)
        return out.reshape(q.shape[:-1])

    def in_collision(self, checker: CollisionChecker, Q: np.ndarray, times: Any) -> np.ndarray:
        """Whether each configuration may collide at its time [s] (conservative)."""
        return self.clearance(checker, Q, times, ceiling=_DECIDES_SIGN) < 0.0

    def first_collision(self, checker: CollisionChecker, Q: np.ndarray, times: np.ndarray
                        ) -> int | None:
        """Index of the first row of ``Q`` (times ascending) that may collide, or None."""
        hit = self.in_collision(checker, np.asarray(Q, dtype=np.float64).reshape(-1, 6), times)
        return int(np.argmax(hit)) if np.any(hit) else None

    # -- static sets for the planners --------------------------------------------------------
    def snapshots(self, now: float, offsets: Sequence[float]) -> tuple:
        """Spheres covering each obstacle at each of ``offsets`` [s] after ``now`` (unbounded
        ones left out: no static set holds them)."""
        shapes: list[Sphere] = []
        tau = now - self.observed_at
        for s in offsets:
            shapes.extend(self._cover(tau + float(s), tau + float(s)) or ())
        return tuple(shapes)

    def nominal(self, now: float, offsets: Sequence[float]) -> tuple:
        """The observed shapes where the obstacles would be ``offsets`` [s] after ``now`` if
        they kept their observed velocities (a guess, not a bound; still ones left out)."""
        tau = now - self.observed_at
        moving = self.speeds > 0.0
        shapes = []
        for s in offsets:
            at = self.centers + self.velocities * (tau + float(s))
            for i in np.flatnonzero(moving):
                shapes.append(Box(center=at[i], half_extents=self.half_extents[i])
                              if self.is_box[i] else Sphere(center=at[i], radius=self.radii[i]))
        return tuple(shapes)

    def dense_sweep(self, now: float, duration: float) -> tuple:
        """Spheres covering each obstacle over consecutive slices of ``duration`` [s] from
        ``now``."""
        tau = now - self.observed_at
        edges = np.linspace(0.0, duration, max(2, int(np.ceil(duration / SWEEP_SLICE)) + 1))
        shapes: list[Sphere] = []
        for lo, hi in itertools.pairwise(edges):
            shapes.extend(self._cover(tau + float(lo), tau + float(hi)) or ())
        return tuple(shapes)
