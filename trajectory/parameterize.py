"""``time_parameterize``: waypoints + limits -> timed trajectory (TOPP-RA, then Ruckig)."""

from __future__ import annotations

import numpy as np

from trajectory.base import Trajectory
from trajectory.effort import InverseDynamics
from trajectory.errors import InvalidLimitsError, TrajectoryError
from trajectory.jerk import jerk_limited
from trajectory.limits import Limits
from trajectory.path import BlendedPath
from trajectory.slowdown import required_slowdown
from trajectory.timed_path import TimedPath
from trajectory.topp import make_grid, topp_ra
from trajectory.waypoints import clean_waypoints

DEFAULT_PATH_TOLERANCE = 1e-2  # [joint-space Euclidean norm, mixed rad/m]
DEFAULT_SAFETY = 0.98  # planning limits = safety * limits (TOPP-RA's between-gridpoint overshoot)
BLEND_CHECKS = 16  # checks of the TOPP-RA result inside every grid interval of a blend
LINE_CHECKS = 4  # ... of a line (exact there for velocity/acceleration; effort varies with q)
CHECK_MARGIN = 1.0 - 1e-3  # the checks aim below the limits: peaks between check points
EFFORT_CHECKS = 3  # effort checks of the TOPP-RA result inside every grid interval
EFFORT_CHECK_RATE = 100.0  # [Hz] effort check of the jerk-limited result ...
EFFORT_CHECK_MARGIN = 0.97  # ... aiming this far below the effort limit (peaks between samples)


def time_parameterize(
    waypoints: object,
    max_velocity: object,
    max_acceleration: object,
    max_jerk: object | None = None,
    max_effort: object | None = None,
    inverse_dynamics: InverseDynamics | None = None,
    *,
    path_tolerance: float = DEFAULT_PATH_TOLERANCE,
    safety: float = DEFAULT_SAFETY,
) -> Trajectory:
    """Time the piecewise-linear joint path through ``waypoints`` (M, dof), rest to rest.

    1. Repeated consecutive waypoints are merged; the corners are replaced by C2 blends that
       stay within ``path_tolerance`` (Euclidean joint-space distance) of the polyline.
    2. TOPP-RA with velocity, acceleration and (if ``max_effort``) effort limits through the
       batched rigid-body ``inverse_dynamics(q, qd, qdd)``, all scaled by ``safety``. The result
       is checked on every gridpoint and ``BLEND_CHECKS`` (``LINE_CHECKS``) points inside each
       grid interval of a blend (a line) against the full limits; if TOPP-RA's grid let a
       limit be exceeded between gridpoints (toppra issues #56, #150), the whole motion is
       slowed uniformly just enough.
    3. With ``max_jerk``: the jerk-limited scheme of :mod:`trajectory.jerk` (Ruckig along the
       same path, no stop at waypoints), then the same uniform slowdown if efforts need it.

    The result starts at ``waypoints[0]`` and ends at ``waypoints[-1]`` exactly, at rest. It
    carries ``waypoints`` (merged), ``path`` (the blended path), ``path_tolerance`` and
    ``topp_duration`` (the raw TOPP-RA duration [s] at ``safety`` x limits, before any
    slowdown: the time-optimal reference the jerk-limited result is compared with).

    Raises :class:`InvalidWaypointsError`, :class:`InvalidLimitsError`, and
    :class:`InfeasibleTrajectoryError` (e.g. an effort limit below the static gravity load).
    """
    limits = Limits(max_velocity, max_acceleration, max_jerk, max_effort)
    w = clean_waypoints(waypoints, limits.dof)
    if not (np.isfinite(path_tolerance) and path_tolerance > 0.0):
        raise TrajectoryError(f"path_tolerance must be finite and > 0, got {path_tolerance}")
    if not (0.0 < safety <= 1.0):
        raise TrajectoryError(f"safety must be in (0, 1], got {safety}")
    if limits.max_effort is not None and inverse_dynamics is None:
        raise InvalidLimitsError("max_effort needs inverse_dynamics(q, qd, qdd) to evaluate it")
    effort_model = inverse_dynamics if limits.max_effort is not None else None
    path = BlendedPath(w, path_tolerance)
    grid = make_grid(path)
    sd = topp_ra(path, limits.scaled(safety), grid, effort_model)
    ref = TimedPath(path, grid, sd)
    topp_duration = ref.duration
    factor = required_slowdown(ref.sample_at_path(_check_points(path, grid)),
                               limits.scaled(CHECK_MARGIN), None, check_jerk=False)
    if effort_model is not None:  # the expensive part: fewer points
        frac = np.arange(1, EFFORT_CHECKS + 1) / (EFFORT_CHECKS + 1)
        s_eff = np.concatenate([grid, (grid[:-1, None] + np.diff(grid)[:, None] * frac).ravel()])
        factor = max(factor, required_slowdown(ref.sample_at_path(s_eff),
                                               limits.scaled(CHECK_MARGIN), effort_model,
                                               check_jerk=False))
    if factor > 1.0:
        ref = ref.time_scaled(factor)
    traj: Trajectory = ref
    if limits.max_jerk is not None:
        traj = jerk_limited(ref, limits.scaled(safety), effort_model)
        if effort_model is not None:
            _, smp = traj.sample_uniform(EFFORT_CHECK_RATE)
            check = Limits(limits.max_velocity, limits.max_acceleration, limits.max_jerk,
                           limits.max_effort * EFFORT_CHECK_MARGIN)
            factor = required_slowdown(smp, check, effort_model)
            if factor > 1.0:
                traj = traj.time_scaled(factor)
    traj.waypoints, traj.path = w, path  # declared on Trajectory; time_scaled keeps them
    traj.path_tolerance, traj.topp_duration = float(path_tolerance), topp_duration
    return traj


def _check_points(path: BlendedPath, grid: np.ndarray) -> np.ndarray:
    """Gridpoints plus ``BLEND_CHECKS`` / ``LINE_CHECKS`` points inside every interval."""
    lo, width = grid[:-1], np.diff(grid)
    piece = np.clip(np.searchsorted(path.s0, lo + 0.5 * width, side="right") - 1, 0,
                    len(path.s0) - 1)
    blend = path.is_blend[piece]
    parts = [grid]
    for mask, n in ((blend, BLEND_CHECKS), (~blend, LINE_CHECKS)):
        frac = np.arange(1, n + 1) / (n + 1)
        parts.append((lo[mask, None] + width[mask, None] * frac).ravel())
    return np.concatenate(parts)
