"""Damped-least-squares numeric IK: the independent alternative to the closed form of ``ik``.

Each iteration solves (J W J^T + lambda^2 I) y = e, dq = W J^T y, where e is the position error
[m] (and, for a pose target, the orientation error 1/2 sum_k r_k x r_k^target [rad]); the step is
limited to ``max_step`` [rad or m]; joints at a limit that the step would push outward
are frozen for that step (their Jacobian column zeroed) and the rest re-solved. Batched.
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot import kinematics
from redarm_gym.robot.jacobian import geometric_jacobian


def orientation_error(rot: np.ndarray, rot_target: np.ndarray) -> np.ndarray:
    """Small-angle rotation vector [rad] taking rot to rot_target: (N, 3, 3) x2 -> (N, 3)."""
    return 0.5 * np.cross(rot.transpose(0, 2, 1), rot_target.transpose(0, 2, 1)).sum(axis=1)


def _dls_step(jac: np.ndarray, e: np.ndarray, damping: float, eye: np.ndarray) -> np.ndarray:
    """dq = J^T (J J^T + damping^2 I)^-1 e for stacks of Jacobians (N, m, 6), errors (N, m)."""
    y = np.linalg.solve(jac @ jac.transpose(0, 2, 1) + damping**2 * eye, e[..., None])
    return (jac.transpose(0, 2, 1) @ y)[..., 0]


def solve_dls(target: np.ndarray, q0: np.ndarray, lower: np.ndarray, upper: np.ndarray, *,
              damping: float, tol: float, max_iterations: int, max_step: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """Iterate from q0 (N, 6) to targets (N, 3) or (N, 4, 4); returns q (N, 6), converged (N,)."""
    is_pose = target.ndim == 3
    p_t = target[:, :3, 3] if is_pose else target
    rows = 6 if is_pose else 3
    q = np.clip(q0.copy(), lower, upper)
    err_norm = np.full(len(q), np.inf)
    active = np.ones(len(q), dtype=bool)
    eye = np.eye(rows)
    for _ in range(max_iterations):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        pose = kinematics.tool_pose(q[idx])
        e = p_t[idx] - pose[:, :3, 3]
        if is_pose:
            e = np.concatenate([e, orientation_error(pose[:, :3, :3], target[idx, :3, :3])], 1)
        err_norm[idx] = np.linalg.norm(e, axis=1)
        done = err_norm[idx] < tol
        active[idx[done]] = False
        idx, e = idx[~done], e[~done]
        if idx.size == 0:
            break
        jac = geometric_jacobian(q[idx])[:, :rows]
        dq = _dls_step(jac, e, damping, eye)
        # joints at a limit that the step pushes outward are frozen and the step re-solved
        blocked = ((q[idx] <= lower) & (dq < 0)) | ((q[idx] >= upper) & (dq > 0))
        if np.any(blocked):
            dq = _dls_step(jac * ~blocked[:, None, :], e, damping, eye)
        scale = np.minimum(1.0, max_step / np.maximum(np.abs(dq).max(axis=1), 1e-300))
        q[idx] = np.clip(q[idx] + scale[:, None] * dq, lower, upper)
    return q, err_norm < tol
