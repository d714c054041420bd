"""The joint servo: how the env's joints follow a commanded velocity, within the spec's limits.

The joints are driven kinematically (PyBullet is the contact oracle, not the integrator): per
physics substep of ``dt`` [s] each joint's velocity moves towards the commanded velocity
``v_cmd`` by at most ``max_acceleration * dt``, then the position integrates it. Near a joint
limit the target velocity is capped at sqrt(2 max_acceleration distance) so the joint brakes
to rest at the limit; a joint that still reaches it stops there (velocity set to zero, at most
one substep's worth of acceleration). ``|v_cmd| <= max_velocity`` by construction of the
commands (``command_velocity``), so velocity and acceleration limits hold, and with them the
effort limits (inverse dynamics along bang-bang servo motions stays below ``max_effort``,
checked in ``tests/envs/test_servo.py``).

Why kinematic: with links of 150 kg .. 3 t, PyBullet's position motors need small time steps and
tuned gains to track without oscillating, and full dynamics at 240 Hz cannot give the
2,000 env steps/s the env promises.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def servo_substep(q: np.ndarray, qd: np.ndarray, v_cmd: np.ndarray, dt: float,
                  lower: np.ndarray, upper: np.ndarray, max_acceleration: np.ndarray) -> None:
    """Advance q [rad|m] and qd [rad/s|m/s] (both (6,), in place) by one substep ``dt`` [s]."""
    for i in range(q.shape[0]):
        dv_max = max_acceleration[i] * dt
        # brake for the joint limits: the end-of-substep velocity v must still stop at the
        # limit, v^2 <= 2 a (d - (qd + v) dt / 2), with d the distance to it
        a = max_acceleration[i]
        d_up = max(upper[i] - q[i] - 0.5 * qd[i] * dt, 0.0)
        d_down = max(q[i] - lower[i] + 0.5 * qd[i] * dt, 0.0)
        v_up = 0.5 * (-a * dt + math.sqrt(a * a * dt * dt + 8.0 * a * d_up))
        v_down = -0.5 * (-a * dt + math.sqrt(a * a * dt * dt + 8.0 * a * d_down))
        target = min(max(v_cmd[i], v_down), v_up)
        dv = target - qd[i]
        if dv > dv_max:
            dv = dv_max
        elif dv < -dv_max:
            dv = -dv_max
        v_new = qd[i] + dv
        x = q[i] + 0.5 * (qd[i] + v_new) * dt
        if x >= upper[i]:
            x = upper[i]
            v_new = 0.0 if v_new > 0.0 else v_new
        elif x <= lower[i]:
            x = lower[i]
            v_new = 0.0 if v_new < 0.0 else v_new
        q[i] = x
        qd[i] = v_new


@numba.njit(cache=True, nogil=True)
def _rollout_kernel(q0: np.ndarray, qd0: np.ndarray, v_cmd: np.ndarray, dt: float,
                    lower: np.ndarray, upper: np.ndarray, max_acceleration: np.ndarray,
                    out_q: np.ndarray, out_qd: np.ndarray) -> None:
    for c in range(v_cmd.shape[0]):
        q = q0.copy()
        qd = qd0.copy()
        for k in range(v_cmd.shape[1]):
            servo_substep(q, qd, v_cmd[c, k], dt, lower, upper, max_acceleration)
            out_q[c, k] = q
            out_qd[c, k] = qd


def servo_rollout(q: np.ndarray, qd: np.ndarray, v_cmd: np.ndarray, dt: float,
                  lower: np.ndarray, upper: np.ndarray, max_acceleration: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The env's servo applied to n candidate command sequences from one state.

    ``v_cmd`` (n, K, 6): the commanded velocity of each of K substeps of ``dt`` [s] (repeat a
    control period's command ``physics_substeps`` times). Returns positions and velocities
    (n, K, 6) after each substep, exactly as ``AvoidEnv.step`` would produce them.
    """
    v = np.ascontiguousarray(v_cmd, dtype=np.float64)
    if v.ndim != 3 or v.shape[2] != 6:
        raise ValueError(f"v_cmd must have shape (n, K, 6), got {v.shape}")
    out_q = np.empty_like(v)
    out_qd = np.empty_like(v)
    _rollout_kernel(np.asarray(q, dtype=np.float64), np.asarray(qd, dtype=np.float64), v,
                    float(dt), np.asarray(lower, dtype=np.float64),
                    np.asarray(upper, dtype=np.float64),
                    np.asarray(max_acceleration, dtype=np.float64), out_q, out_qd)
    return out_q, out_qd


def command_velocity(action: np.ndarray, q: np.ndarray, velocity_mode: bool,
                     control_dt: float, lower: np.ndarray, upper: np.ndarray,
                     max_velocity: np.ndarray) -> np.ndarray:
    """The joint velocity [rad/s|m/s] commanded for one control period by an action in [-1, 1].

    Position-increment mode: target = clip(q + action * max_velocity * control_dt, lower,
    upper) and the command is (target - q) / control_dt. Velocity mode: action * max_velocity.
    """
    if velocity_mode:
        return action * max_velocity
    target = np.minimum(np.maximum(q + action * max_velocity * control_dt, lower), upper)
    return (target - q) / control_dt


def action_for_target(q_target: np.ndarray, q: np.ndarray, control_dt: float,
                      max_velocity: np.ndarray) -> np.ndarray:
    """The action in [-1, 1] that moves the joints from ``q`` towards ``q_target`` [rad|m] in
    one control period: the inverse of ``command_velocity`` in either mode.

    (q_target - q) / (max_velocity * control_dt), clipped to [-1, 1]. Its command is the
    velocity (q_target - q) / control_dt whenever that is within +-max_velocity (and, in
    position-increment mode, ``q_target`` within the joint limits).
    """
    return np.clip((q_target - q) / (max_velocity * control_dt), -1.0, 1.0)
