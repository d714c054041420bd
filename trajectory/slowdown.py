"""Uniform time scaling that brings sampled states back within the limits.

Slowing a trajectory down by k (t -> k t) divides velocities by k, accelerations by k^2 and
jerks by k^3. For rigid-body efforts tau = I + g with I = ID(q, qd, qdd) - g(q) the inertial
and Coriolis part I (quadratic in the time derivatives) is divided by k^2 while gravity g stays:
|g + I / k^2| <= L needs k^2 >= I / (L - g) (I > 0) or k^2 >= -I / (L + g) (I < 0).
"""

from __future__ import annotations

import numpy as np

from trajectory.base import TrajectorySample
from trajectory.effort import InverseDynamics
from trajectory.errors import InfeasibleTrajectoryError
from trajectory.limits import Limits

SLOWDOWN_MARGIN = 1.0 + 1e-9  # relative: the scaled result lands strictly inside the limits


def required_slowdown(sample: TrajectorySample, limits: Limits,
                      inverse_dynamics: InverseDynamics | None = None,
                      check_jerk: bool = True) -> float:
    """Smallest factor k >= 1 so that the states in ``sample`` (N, dof) slowed by k are within
    ``limits``. Raises :class:`InfeasibleTrajectoryError` if gravity alone exceeds an effort."""
    k = max(1.0,
            float(np.max(np.abs(sample.velocities) / limits.max_velocity)),
            float(np.sqrt(np.max(np.abs(sample.accelerations) / limits.max_acceleration))))
    if check_jerk and limits.max_jerk is not None:
        k = max(k, float(np.cbrt(np.max(np.abs(sample.jerks) / limits.max_jerk))))
    if limits.max_effort is not None and inverse_dynamics is not None:
        q = sample.positions
        zero = np.zeros_like(q)
        grav = np.asarray(inverse_dynamics(q, zero, zero), dtype=float)
        big = limits.max_effort
        if np.any(np.abs(grav) > big):
            i, j = np.argwhere(np.abs(grav) > big)[0]
            raise InfeasibleTrajectoryError(
                f"effort limit of joint {j} ({big[j]:.6g}) is below the static load "
                f"{abs(grav[i, j]):.6g} at q={q[i].tolist()}")
        inert = np.asarray(inverse_dynamics(q, sample.velocities, sample.accelerations),
                           dtype=float) - grav
        with np.errstate(divide="ignore", invalid="ignore"):
            need = np.where(inert > 0.0, inert / (big - grav), -inert / (big + grav))
        need = np.where(inert == 0.0, 0.0, need)
        if not np.all(np.isfinite(need)):
            raise InfeasibleTrajectoryError(
                "an effort limit equals the static load where the motion needs extra effort")
        k = max(k, float(np.sqrt(need.max(initial=0.0))))
    return k * SLOWDOWN_MARGIN if k > 1.0 else 1.0
