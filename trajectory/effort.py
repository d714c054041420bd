"""Joint efforts along a path, from a batched rigid-body inverse dynamics.

With qd = P'(s) sd and qdd = P'(s) sdd + P''(s) sd^2, an inverse dynamics without friction is
quadratic in qd, so along the path

    tau = a(s) sdd + b(s) sd^2 + c(s),
    a = ID(q, 0, P') - g,   b = ID(q, P', P'') - g,   c = g = ID(q, 0, 0),

which is linear in (sdd, sd^2): three batched calls cover a whole grid of path positions.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from trajectory.path import BlendedPath

InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""``inverse_dynamics(q, qd, qdd)``: (N, dof) each -> joint efforts (N, dof) [N m or N]."""


def effort_coefficients(path: BlendedPath, s: np.ndarray, inverse_dynamics: InverseDynamics
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a, b, c) at path parameters s (N,), each (N, dof): tau = a sdd + b sd^2 + c."""
    q, qs, qss = path(s, 0), path(s, 1), path(s, 2)
    zero = np.zeros_like(q)
    grav = np.asarray(inverse_dynamics(q, zero, zero), dtype=float)
    a = np.asarray(inverse_dynamics(q, zero, qs), dtype=float) - grav
    b = np.asarray(inverse_dynamics(q, qs, qss), dtype=float) - grav
    return a, b, grav
