"""``PathTrack``: a joint-space path followed at a chosen speed, and the servo's rollouts along it.

A geometric path (waypoints, no timing) is parameterised by ``sigma`` [s]: the time it takes
at full speed, segment by segment (``max_j |dq_j| / max_velocity_j``), so that moving along it
at rate r (sigma advancing r seconds per second, |r| <= 1) keeps every joint within its
velocity limit. ``PathTrack`` samples it densely in sigma.

``track_rollouts`` predicts what the env's servo does when the follower tracks the path at
each of several rates for a few control periods and then brakes (zero command): the follower's
own law (``track_target``), run closed-loop on the servo's predicted state, so that the first
period of each rollout is exactly the motion of the action the follower would send.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from redarm_gym.envs.servo import servo_substep

SAMPLES_PER_SECOND = 400.0  # path samples per second of full-speed motion (corners are cut
# by at most one sample: the path is a guide, every rollout is checked itself)
PROJECTION_WINDOW = 0.5  # [s] of path ahead searched for the point nearest the arm
ARRIVAL_BRAKING = 0.8  # share of each joint's acceleration used to settle at the path's end
ARRIVAL_WINDOW = 1.0  # [s] of path before its end within which joints approach it braking


class PathTrack:
    """A path through ``waypoints`` (K, 6) [rad|m], sampled every ``h`` [s] of full-speed
    motion; ``length`` [s] is its full-speed duration."""

    def __init__(self, waypoints: np.ndarray, max_velocity: np.ndarray) -> None:
        w = np.asarray(waypoints, dtype=np.float64).reshape(-1, 6)
        seg = np.max(np.abs(np.diff(w, axis=0)) / max_velocity, axis=1) if len(w) > 1 else []
        knots = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(knots[-1])
        n = max(2, math.ceil(self.length * SAMPLES_PER_SECOND) + 1)
        self.h = self.length / (n - 1)
        sigmas = np.linspace(0.0, self.length, n)
        if self.length > 0.0:
            keep = np.concatenate([[True], np.diff(knots) > 0.0])
            grid = np.column_stack([np.interp(sigmas, knots[keep], w[keep, j]) for j in range(6)])
        else:
            grid = np.repeat(w[:1], n, axis=0)
        self.grid = np.ascontiguousarray(grid)
        self.waypoints = w

    @property
    def goal(self) -> np.ndarray:
        """The path's last configuration."""
        return self.grid[-1]

    def at(self, sigma: float) -> np.ndarray:
        """The configuration (6,) at ``sigma`` [s] (clamped to the path)."""
        return _at(self.grid, self.h, float(sigma))


@numba.njit(cache=True, nogil=True)
def _at(grid: np.ndarray, h: float, sigma: float) -> np.ndarray:
    n = grid.shape[0]
    if h <= 0.0:
        return grid[0].copy()
    x = min(max(sigma / h, 0.0), n - 1.0)
    i = min(int(x), n - 2)
    w = x - i
    return (1.0 - w) * grid[i] + w * grid[i + 1]


@numba.njit(cache=True, nogil=True)
def _nearest_ahead(grid: np.ndarray, h: float, sigma: float, q: np.ndarray,
                   max_velocity: np.ndarray) -> float:
    """The path parameter [s] within ``PROJECTION_WINDOW`` ahead of ``sigma`` whose point is
    nearest ``q`` (in seconds of full-speed motion), ``sigma`` itself on ties."""
    if h <= 0.0:
        return sigma
    n = grid.shape[0]
    i0 = min(int(sigma / h), n - 1)
    i1 = min(n - 1, i0 + int(PROJECTION_WINDOW / h) + 1)
    best, best_i = np.inf, -1
    for i in range(i0, i1 + 1):
        d = 0.0
        for j in range(6):
            d = max(d, abs(grid[i, j] - q[j]) / max_velocity[j])
        if d < best:
            best, best_i = d, i
    return max(sigma, best_i * h)


@numba.njit(cache=True, nogil=True)
def track_target(grid: np.ndarray, h: float, sigma: float, rate: float, q: np.ndarray,
                 dt: float, max_velocity: np.ndarray, max_acceleration: np.ndarray,
                 lead_max: float, stop_rate: float) -> tuple[np.ndarray, float]:
    """The follower's law for one control period: the next path parameter and its target.

    sigma advances by ``rate * dt``, the rate capped by sqrt(2 ``stop_rate`` * remaining) so
    the path's end is approached decelerating, and not at all while the target leads ``q``
    by more than ``lead_max`` [s] of full-speed motion (the arm catches up first); when the
    arm has run ahead of sigma (it brakes when the rate drops), sigma first moves up to the
    path point nearest the arm (``_nearest_ahead``), so the arm is never pulled back. At the
    path's end the target is the end itself. Within ``ARRIVAL_WINDOW`` of the end, each joint
    moves towards the end's value no faster than it can brake for it (sqrt(2
    ``ARRIVAL_BRAKING`` a_max distance)), so the arm settles without overshooting even when it
    lags the path (the rate's cap limits the path point, not the arm catching up with it).
    """
    length = h * (grid.shape[0] - 1)
    sigma = max(sigma, _nearest_ahead(grid, h, sigma, q, max_velocity))
    remaining = max(length - sigma, 0.0)
    cap = math.sqrt(2.0 * stop_rate * remaining)
    r = min(rate, cap)
    new = min(max(sigma + r * dt, 0.0), length)
    target = _at(grid, h, new)
    lead = 0.0
    for j in range(6):
        lead = max(lead, abs(target[j] - q[j]) / max_velocity[j])
    if lead > lead_max + abs(r) * dt and new != sigma:
        new = sigma
        target = _at(grid, h, sigma)
    if length - new <= ARRIVAL_WINDOW:
        end = grid[grid.shape[0] - 1]
        for j in range(6):
            e = target[j] - q[j]
            to_end = end[j] - q[j]
            if e * to_end <= 0.0:
                continue  # this joint moves away from the end's value (or not at all)
            v = min(abs(e) / dt,
                    math.sqrt(2.0 * ARRIVAL_BRAKING * max_acceleration[j] * abs(to_end)))
            target[j] = q[j] + math.copysign(v * dt, e)
    return target, new


@numba.njit(cache=True, nogil=True)
def _rollouts(q0: np.ndarray, qd0: np.ndarray, grid: np.ndarray, h: float, sigma0: float,
              rates: np.ndarray, n_go: int, n_brake: int, n_sub: int, dt: float,
              lower: np.ndarray, upper: np.ndarray, max_velocity: np.ndarray,
              max_acceleration: np.ndarray, lead_max: float, stop_rate: float,
              out_q: np.ndarray, out_qd: np.ndarray, out_sigma: np.ndarray,
              out_target: np.ndarray) -> None:
    dt_sub = dt / n_sub
    v_cmd = np.zeros(6)
    for c in range(rates.shape[0]):
        q = q0.copy()
        qd = qd0.copy()
        sigma = sigma0
        for k in range(n_go + n_brake):
            if k < n_go:
                target, sigma = track_target(grid, h, sigma, rates[c], q, dt, max_velocity,
                                             max_acceleration, lead_max, stop_rate)
                for j in range(6):  # command_velocity of action_for_target(target)
                    t = min(max(target[j], lower[j]), upper[j])
                    v = (t - q[j]) / dt
                    v_cmd[j] = min(max(v, -max_velocity[j]), max_velocity[j])
                if k == 0:
                    out_sigma[c] = sigma
                    out_target[c] = target
            else:
                v_cmd[:] = 0.0
            for s in range(n_sub):
                servo_substep(q, qd, v_cmd, dt_sub, lower, upper, max_acceleration)
                out_q[c, k * n_sub + s] = q
                out_qd[c, k * n_sub + s] = qd


def track_rollouts(track: PathTrack, q: np.ndarray, qd: np.ndarray, sigma: float,
                   rates: np.ndarray, n_go: int, n_brake: int, arm: Any,
                   control_dt: float, physics_substeps: int, lead_max: float,
                   stop_rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Servo positions and velocities (n, physics_substeps (n_go + n_brake), 6) after each
    substep for each of ``rates`` (n,): tracking ``track`` from ``sigma`` [s] at that rate for
    ``n_go`` control periods, then braking ``n_brake`` periods; the path parameter (n,) and
    the target (n, 6) of each rollout's first period."""
    rates = np.ascontiguousarray(rates, dtype=np.float64)
    m = physics_substeps * (n_go + n_brake)
    out_q = np.empty((len(rates), m, 6))
    out_qd = np.empty((len(rates), m, 6))
    out_sigma = np.full(len(rates), float(sigma))
    out_target = np.empty((len(rates), 6))
    _rollouts(np.asarray(q, dtype=np.float64), np.asarray(qd, dtype=np.float64), track.grid,
              track.h, float(sigma), rates, int(n_go), int(n_brake), int(physics_substeps),
              float(control_dt), arm.lower, arm.upper, arm.max_velocity, arm.max_acceleration,
              float(lead_max), float(stop_rate), out_q, out_qd, out_sigma,
              out_target)
    return out_q, out_qd, out_sigma, out_target
