"""TOPP-RA (toppra) on a :class:`BlendedPath`: joint velocity, acceleration and effort limits.

The effort constraint uses :func:`trajectory.effort.effort_coefficients` (toppra's canonical
linear form, u = sdd, x = sd^2), three batched inverse-dynamics calls for the whole grid.
"""

from __future__ import annotations

import functools
import itertools
import logging
import types

import numpy as np

from trajectory.effort import InverseDynamics
from trajectory.errors import InfeasibleTrajectoryError
from trajectory.limits import Limits
from trajectory.path import BlendedPath

LINE_SPACING = 1.0 / 20  # lines get a gridpoint every this fraction of the path length
LINE_MIN_POINTS = 2  # interior gridpoints per line (at least: a rest-to-rest line needs them)
BLEND_STEP = 0.2  # [rad] of blend turning angle per gridpoint inside a blend
BLEND_MIN_POINTS = 6  # interior gridpoints per blend (at least)


def make_grid(path: BlendedPath) -> np.ndarray:
    """Gridpoints [path parameter]: every piece boundary; inside each line at least
    ``LINE_MIN_POINTS`` and one per ``LINE_SPACING`` of the path; inside each blend at least
    ``BLEND_MIN_POINTS`` and one per ``BLEND_STEP`` of turning.

    On a line the joint acceleration is P' sdd with P' constant, so TOPP-RA's constraints hold
    between gridpoints exactly; in a blend P' and P'' vary, hence the denser grid there.
    """
    n = np.where(path.is_blend,  # intervals per piece
                 np.maximum(BLEND_MIN_POINTS, np.ceil(path.angle / BLEND_STEP)),
                 np.maximum(LINE_MIN_POINTS,
                            np.ceil(path.length / (LINE_SPACING * path.total_length)))
                 ).astype(int) + 1
    piece = np.repeat(np.arange(len(n)), n - 1)
    j = np.arange(len(piece)) - np.repeat(np.cumsum(n - 1) - (n - 1), n - 1) + 1  # 1 .. n-1
    inner = path.s0[piece] + path.length[piece] * j / n[piece]
    grid = np.unique(np.concatenate([path.piece_boundaries, inner]))
    keep = np.concatenate([[True], np.diff(grid) > 1e-12 * max(1.0, path.total_length)])
    grid = grid[keep]
    grid[-1] = path.total_length
    return grid


class _SubPath:
    """The part [lo, hi] of a path, for toppra (which needs gridpoints spanning the interval)."""

    def __init__(self, path: BlendedPath, lo: float, hi: float) -> None:
        self.path, self.lo, self.hi = path, lo, hi
        self._cache_s: np.ndarray | None = None
        self._cache: list[np.ndarray] = []

    @property
    def dof(self) -> int:
        return self.path.dof

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.lo, self.hi])

    def __call__(self, s: object, order: int = 0) -> np.ndarray:
        # the velocity and acceleration constraints both ask for P' (and P'') at the same
        # gridpoints: evaluate P, P', P'' there once
        if order <= 2 and isinstance(s, np.ndarray) and s.ndim == 1 and s.size > 1:
            if self._cache_s is None or not np.array_equal(s, self._cache_s):
                self._cache_s = s.copy()
                self._cache = self.path.derivatives(s, 2)
            return self._cache[order].copy()
        return self.path(s, order)


@functools.cache
def _toppra_algorithm() -> types.ModuleType:
    """Import ``toppra.algorithm`` (lazily: toppra imports matplotlib.pyplot at import) and, on
    this first import only, quiet toppra's logger to errors (it logs every parameterisation);
    a level the caller sets afterwards is kept."""
    import toppra.algorithm

    logging.getLogger("toppra").setLevel(logging.ERROR)
    return toppra.algorithm


def topp_ra(
    path: BlendedPath,
    limits: Limits,
    gridpoints: np.ndarray,
    inverse_dynamics: InverseDynamics | None = None,
) -> np.ndarray:
    """Time-optimal path velocities sd (N,) at ``gridpoints`` (N,), rest to rest.

    The path is cut at its cusps (reversals, where the motion must stop): each part is a
    separate rest-to-rest TOPP-RA problem. Raises :class:`InfeasibleTrajectoryError` when
    toppra finds no parameterisation.
    """
    toppra_algorithm = _toppra_algorithm()
    from trajectory._toppra_constraints import (
        AccelerationConstraint,
        EffortConstraint,
        VelocityConstraint,
    )

    constraints = [VelocityConstraint(limits.max_velocity),
                   AccelerationConstraint(limits.max_acceleration)]
    if limits.max_effort is not None:
        if inverse_dynamics is None:
            raise InfeasibleTrajectoryError(
                "max_effort was given without inverse_dynamics: cannot evaluate efforts")
        constraints.append(EffortConstraint(inverse_dynamics, limits.max_effort))
    stops = [int(np.argmin(np.abs(gridpoints - c))) for c in path.cusps]
    cuts = sorted({0, len(gridpoints) - 1, *stops})
    sd = np.zeros(len(gridpoints))
    for lo, hi in itertools.pairwise(cuts):
        grid = gridpoints[lo:hi + 1]
        algo = toppra_algorithm.TOPPRA(constraints, _SubPath(path, grid[0], grid[-1]),
                                         gridpoints=grid, solver_wrapper="seidel")
        try:
            _, part, _ = algo.compute_parameterization(0.0, 0.0)
        except (ArithmeticError, RuntimeError) as exc:  # numerical failure inside toppra
            raise InfeasibleTrajectoryError(f"TOPP-RA failed numerically: {exc}") from exc
        if part is None or not np.all(np.isfinite(part)):
            raise InfeasibleTrajectoryError(
                "TOPP-RA found no feasible parameterisation of the path under the given "
                f"limits (toppra: {algo.problem_data.return_code})")
        sd[lo + 1:hi] = np.maximum(np.asarray(part, dtype=float)[1:-1], 0.0)
    return sd
