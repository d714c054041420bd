"""toppra constraint classes (imported lazily: toppra imports matplotlib.pyplot at import)."""

from __future__ import annotations

import numpy as np
from toppra.constraint import DiscretizationType, LinearConstraint
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from trajectory.effort import InverseDynamics, effort_coefficients
from trajectory.errors import InfeasibleTrajectoryError


class EffortConstraint(LinearConstraint):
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


class VelocityConstraint(LinearConstraint):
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


class AccelerationConstraint(LinearConstraint):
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
