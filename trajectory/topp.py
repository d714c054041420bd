"""TOPP-RA on a :class:`BlendedPath`: joint velocity, acceleration and effort limits.

In the state x = sd^2 and control u = sdd (s the path parameter), joint velocity, acceleration
and effort along the path are

    qd = P' sd,   qdd = P' u + P'' x,   tau = a u + b x + c   (:mod:`trajectory.effort`),

so |qd_j| <= v_j bounds x at each gridpoint and |qdd_j| <= a_j, |tau_j| <= e_j are linear rows
in (u, x). Acceleration and effort rows use toppra's interpolation discretisation: a stage's
(u, x) must satisfy them at both of its gridpoints (at s_{i+1} with x_{i+1} = x + 2 D_i u), so
no interval ends unconstrained. The rows go to the reachability recursion of
:mod:`trajectory.reachability`.
"""

from __future__ import annotations

import itertools

import numpy as np

from trajectory.effort import InverseDynamics, effort_coefficients
from trajectory.errors import InfeasibleTrajectoryError
from trajectory.limits import Limits
from trajectory.path import BlendedPath
from trajectory.reachability import OK, UNCONTROLLABLE, controllable_sets, forward_pass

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


def cusp_cuts(path: BlendedPath, gridpoints: np.ndarray) -> list[int]:
    """Indices of the first and last gridpoint and of the gridpoints nearest the cusps, sorted:
    the motion stops there, so each pair of neighbours bounds a rest-to-rest problem."""
    stops = (int(np.argmin(np.abs(gridpoints - c))) for c in path.cusps)
    return sorted({0, len(gridpoints) - 1, *stops})


def velocity_bound(first: np.ndarray, max_velocity: np.ndarray) -> np.ndarray:
    """Largest x = sd^2 (N,) with |P'_j| sd <= v_j at each gridpoint (inf where P' = 0);
    ``first`` is P' (N, dof)."""
    speed = np.abs(first)
    with np.errstate(divide="ignore"):
        sd_max = np.min(np.where(speed > 0.0, max_velocity / speed, np.inf), axis=1)
    return sd_max**2


def interpolated_rows(a: np.ndarray, b: np.ndarray, c: np.ndarray, limit: np.ndarray,
                      deltas: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows (A, B, C), each (N - 1, 4 dof), of |a u + b x + c| <= limit at both gridpoints of
    every stage: a, b, c are (N, dof) at the gridpoints, ``deltas`` (N - 1,) the steps."""
    a_next = a[1:] + 2.0 * deltas[:, None] * b[1:]  # at s_{i+1}: x_{i+1} = x + 2 D_i u
    A = np.concatenate([a[:-1], -a[:-1], a_next, -a_next], axis=1)
    B = np.concatenate([b[:-1], -b[:-1], b[1:], -b[1:]], axis=1)
    C = np.concatenate([c[:-1] - limit, -c[:-1] - limit, c[1:] - limit, -c[1:] - limit], axis=1)
    return A, B, C


def _effort_rows(path: BlendedPath, gridpoints: np.ndarray, deltas: np.ndarray,
                 max_effort: np.ndarray, inverse_dynamics: InverseDynamics
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a, b, grav = effort_coefficients(path, gridpoints, inverse_dynamics)
    over = np.abs(grav) > max_effort
    if np.any(over):
        i, j = np.argwhere(over)[0]
        raise InfeasibleTrajectoryError(
            f"effort limit of joint {j} ({max_effort[j]:.6g}) is below the static "
            f"load {abs(grav[i, j]):.6g} at path position s={gridpoints[i]:.6g}: "
            "no motion along this path can hold it"
        )
    return interpolated_rows(a, b, grav, max_effort, deltas)


def topp_ra(
    path: BlendedPath,
    limits: Limits,
    gridpoints: np.ndarray,
    inverse_dynamics: InverseDynamics | None = None,
) -> np.ndarray:
    """Time-optimal path velocities sd (N,) at ``gridpoints`` (N,), rest to rest.

    The path is cut at its cusps (reversals, where the motion must stop): each part is a
    separate rest-to-rest TOPP-RA problem. Raises :class:`InfeasibleTrajectoryError` when no
    parameterisation exists (or a limit cannot hold the path at rest).
    """
    if limits.max_effort is not None and inverse_dynamics is None:
        raise InfeasibleTrajectoryError(
            "max_effort was given without inverse_dynamics: cannot evaluate efforts")
    _, first, second = path.derivatives(gridpoints, 2)
    deltas = np.diff(gridpoints)
    x_max = velocity_bound(first, limits.max_velocity)
    rows = [interpolated_rows(first, second, np.zeros_like(first), limits.max_acceleration,
                              deltas)]
    if limits.max_effort is not None:
        rows.append(_effort_rows(path, gridpoints, deltas, limits.max_effort, inverse_dynamics))
    A, B, C = (np.ascontiguousarray(np.concatenate(r, axis=1)) for r in zip(*rows, strict=True))
    sd = np.zeros(len(gridpoints))
    for lo, hi in itertools.pairwise(cusp_cuts(path, gridpoints)):
        part = slice(lo, hi)  # the stages of this part
        args = (A[part], B[part], C[part], x_max[lo:hi + 1], deltas[part])
        status, stage, K = controllable_sets(*args)
        if status == OK:
            status, stage, x = forward_pass(*args, K)
        if status != OK:
            what = "empty controllable set" if status == UNCONTROLLABLE else "forward pass failed"
            raise InfeasibleTrajectoryError(
                "TOPP-RA found no feasible parameterisation of the path under the given limits "
                f"({what} at gridpoint {lo + stage}, s={gridpoints[lo + stage]:.6g})")
        sd[lo + 1:hi] = np.sqrt(np.maximum(x[1:-1], 0.0))
    return sd
