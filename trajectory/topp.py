"""TOPP-RA (toppra) on a :class:`BlendedPath`: joint velocity, acceleration and effort limits.

The effort constraint is built in one batched pass from a rigid-body inverse-dynamics callable
``inverse_dynamics(q, qd, qdd)`` ((N, dof) each -> (N, dof)), quadratic in qd (no friction):
with qd = q'(s) sd and qdd = q'(s) sdd + q''(s) sd^2,

    tau = a(s) sdd + b(s) sd^2 + c(s),
    a = ID(q, 0, q') - g,   b = ID(q, q', q'') - g,   c = g = ID(q, 0, 0),

which is toppra's canonical linear form (u = sdd, x = sd^2). toppra's own torque constraint
calls the dynamics once per gridpoint; this one calls it three times for the whole grid.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
import toppra
import toppra.algorithm
from toppra.constraint import DiscretizationType, LinearConstraint
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from trajectory.errors import InfeasibleTrajectoryError
from trajectory.limits import Limits
from trajectory.path import BlendedPath

InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]

logging.getLogger("toppra").setLevel(logging.ERROR)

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
    parts = [path.piece_boundaries]
    for k in range(len(path.s0)):
        if path.is_blend[k]:
            n = max(BLEND_MIN_POINTS, int(np.ceil(path.angle[k] / BLEND_STEP))) + 1
        else:
            n = max(LINE_MIN_POINTS,
                    int(np.ceil(path.length[k] / (LINE_SPACING * path.total_length)))) + 1
        parts.append(path.s0[k] + path.length[k] * np.arange(1, n) / n)
    grid = np.unique(np.concatenate(parts))
    keep = np.concatenate([[True], np.diff(grid) > 1e-12 * max(1.0, path.total_length)])
    grid = grid[keep]
    grid[-1] = path.total_length
    return grid


def effort_coefficients(path: BlendedPath, s: np.ndarray, inverse_dynamics: InverseDynamics
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a, b, c) at path parameters s (N,), each (N, dof): tau = a sdd + b sd^2 + c."""
    q, qs, qss = path(s, 0), path(s, 1), path(s, 2)
    zero = np.zeros_like(q)
    grav = np.asarray(inverse_dynamics(q, zero, zero), dtype=float)
    a = np.asarray(inverse_dynamics(q, zero, qs), dtype=float) - grav
    b = np.asarray(inverse_dynamics(q, qs, qss), dtype=float) - grav
    return a, b, grav


class _EffortConstraint(LinearConstraint):
    """|tau_j| <= max_effort_j through a batched rigid-body inverse dynamics.

    Interpolation discretisation: each interval's (sdd, sd^2) must satisfy the constraint at both
    of its gridpoints (with collocation the path acceleration jumps at gridpoints leave the end
    of every interval unconstrained)."""

    def __init__(self, inverse_dynamics: InverseDynamics, max_effort: np.ndarray) -> None:
        super().__init__()
        self.inverse_dynamics = inverse_dynamics
        self.max_effort = max_effort
        self.identical = True
        self.set_discretization_type(DiscretizationType.Interpolation)

    def get_dof(self) -> int:
        return self.max_effort.shape[0]

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        a, b, grav = effort_coefficients(path, gridpoints, self.inverse_dynamics)
        over = np.abs(grav) > self.max_effort
        if np.any(over):
            i, j = np.argwhere(over)[0]
            raise InfeasibleTrajectoryError(
                f"effort limit of joint {j} ({self.max_effort[j]:.6g}) is below the static "
                f"load {abs(grav[i, j]):.6g} at path position s={gridpoints[i]:.6g}: "
                "no motion along this path can hold it"
            )
        dof = a.shape[1]
        F = np.vstack([np.eye(dof), -np.eye(dof)])
        g = np.concatenate([self.max_effort, self.max_effort])
        return canlinear_colloc_to_interpolate(a, b, grav, F, g, None, None, gridpoints,
                                               identical=True)


class _VelocityConstraint(LinearConstraint):
    """|qd_j| = |P'_j(s)| sd <= v_j, as bounds on x = sd^2 (toppra's own class formats its
    limits into a string on construction, which costs more than the constraint itself)."""

    def __init__(self, max_velocity: np.ndarray) -> None:
        super().__init__()
        self.max_velocity = max_velocity

    def get_dof(self) -> int:
        return self.max_velocity.shape[0]

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        qs = np.abs(path(gridpoints, 1))
        with np.errstate(divide="ignore"):
            sd_max = np.min(np.where(qs > 0.0, self.max_velocity / qs, np.inf), axis=1)
        xbound = np.stack([np.zeros_like(sd_max), sd_max**2], axis=1)
        return None, None, None, None, None, None, xbound


class _AccelerationConstraint(LinearConstraint):
    """|qdd_j| = |P'_j sdd + P''_j sd^2| <= a_j, interpolation discretisation (each interval's
    (sdd, sd^2) holds at both of its gridpoints)."""

    def __init__(self, max_acceleration: np.ndarray) -> None:
        super().__init__()
        self.max_acceleration = max_acceleration
        self.identical = True
        self.set_discretization_type(DiscretizationType.Interpolation)

    def get_dof(self) -> int:
        return self.max_acceleration.shape[0]

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        qs, qss = path(gridpoints, 1), path(gridpoints, 2)
        dof = qs.shape[1]
        F = np.vstack([np.eye(dof), -np.eye(dof)])
        g = np.concatenate([self.max_acceleration, self.max_acceleration])
        return canlinear_colloc_to_interpolate(qs, qss, np.zeros_like(qs), F, g, None, None,
                                               gridpoints, identical=True)


class _StopConstraint(LinearConstraint):
    """sd = 0 at the given path positions (cusps of the path)."""

    def __init__(self, stops: np.ndarray, dof: int) -> None:
        super().__init__()
        self.stops = np.asarray(stops, dtype=float)
        self.dof = dof

    def get_dof(self) -> int:
        return self.dof

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        xbound = np.zeros((gridpoints.shape[0], 2))
        xbound[:, 1] = np.inf
        for s in self.stops:
            xbound[np.argmin(np.abs(gridpoints - s)), 1] = 0.0
        return None, None, None, None, None, None, xbound


def topp_ra(
    path: BlendedPath,
    limits: Limits,
    gridpoints: np.ndarray,
    inverse_dynamics: InverseDynamics | None = None,
) -> np.ndarray:
    """Time-optimal path velocities sd (N,) at ``gridpoints`` (N,), rest to rest.

    Raises :class:`InfeasibleTrajectoryError` when toppra finds no parameterisation.
    """
    constraints = [_VelocityConstraint(limits.max_velocity),
                   _AccelerationConstraint(limits.max_acceleration)]
    if limits.max_effort is not None:
        if inverse_dynamics is None:
            raise InfeasibleTrajectoryError(
                "max_effort was given without inverse_dynamics: cannot evaluate efforts")
        constraints.append(_EffortConstraint(inverse_dynamics, limits.max_effort))
    if path.cusps.size:
        constraints.append(_StopConstraint(path.cusps, path.dof))
    algo = toppra.algorithm.TOPPRA(constraints, path, gridpoints=gridpoints,
                                   solver_wrapper="seidel")
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise InfeasibleTrajectoryError(
            "TOPP-RA found no feasible parameterisation of the path under the given limits "
            f"(toppra: {algo.problem_data.return_code})"
        )
    sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
    sd[0] = sd[-1] = 0.0
    return sd
