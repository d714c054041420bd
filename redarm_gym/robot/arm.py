"""``RedArm``: the Table 1 arm in SI units, batched over leading dimensions."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np

from redarm_gym.robot import dynamics, kinematics
from redarm_gym.robot import ik as _ik
from redarm_gym.robot.errors import UnreachableError
from redarm_gym.robot.ik_numeric import solve_dls
from redarm_gym.robot.jacobian import geometric_jacobian, jacobian_one
from redarm_gym.robot.spec import JOINTS, Q_HOME
from redarm_gym.robot.validation import (
    are_float_vectors,
    as_batch,
    as_target,
    broadcast_q,
    is_float_array,
)


class RedArm:
    """The six-joint redundant boom manipulator of the seed paper (Table 1).

    q = (theta1 [rad], theta2 [rad], d3 [m], d4 [m], theta5 [rad], theta6 [rad]). Every method
    accepts arrays of shape (..., 6) and returns results with the same leading dimensions. One
    configuration given as a float64 array (6,) (a target (3,) or (4, 4) for ``ik``) skips the
    batch machinery and goes straight to the compiled kernel: the same values, bit for bit.
    """

    n_joints = len(JOINTS)
    joint_names = tuple(j.name for j in JOINTS)

    def __init__(self) -> None:
        self.lower = np.array([j.lower for j in JOINTS])
        self.upper = np.array([j.upper for j in JOINTS])
        self.max_velocity = np.array([j.max_velocity for j in JOINTS])
        self.max_acceleration = np.array([j.max_acceleration for j in JOINTS])
        self.max_jerk = np.array([j.max_jerk for j in JOINTS])
        self.max_effort = np.array([j.max_effort for j in JOINTS])
        self.q_home = Q_HOME.copy()
        for a in (self.lower, self.upper, self.max_velocity, self.max_acceleration,
                  self.max_jerk, self.max_effort, self.q_home):
            a.setflags(write=False)

    def fk(self, q: object) -> np.ndarray:
        """Tool pose ^0_6T of Eq. (2) [m]: (..., 6) -> (..., 4, 4), base frame {0}."""
        if is_float_array(q, (6,)):  # one configuration: no batch machinery
            pose = kinematics.tool_pose_one(q)
            if pose is not None:
                return pose
        q2d, batch = as_batch(q, "q")
        return kinematics.tool_pose(q2d).reshape((*batch, 4, 4))

    def link_poses(self, q: object) -> np.ndarray:
        """DH frames ^0_iT, i = 1..6 [m]: (..., 6) -> (..., 6, 4, 4); the last is ``fk(q)``."""
        if is_float_array(q, (6,)):
            frames = kinematics.link_frames_one(q)
            if frames is not None:
                return frames
        q2d, batch = as_batch(q, "q")
        return kinematics.link_frames(q2d).reshape((*batch, kinematics.N_FRAMES, 4, 4))

    def ik(self, pose_or_position: object, q_prev: object = None, *,
           split: _ik.Split = "eq9", errors: Literal["raise", "nan"] = "raise") -> np.ndarray:
        """Closed-form IK of section 2.2 (Eqs. (4)-(9), corrected; see ``redarm_gym.robot.ik``).

        ``pose_or_position``: tool poses (..., 4, 4) or tool positions (..., 3) [m] in the base
        frame. ``q_prev`` (6,) or (..., 6): the previous configuration the redundancy rules stay
        close to (default ``q_home``): with a position target theta5 and theta6 keep their
        previous values when feasible, else theta5 moves the least. ``split``: how d3 + d4 is
        shared ("eq9": Eq. (9) of the paper; "min_change": relative to ``q_prev``). Returns
        q (..., 6). Unreachable targets raise ``UnreachableError`` naming the violated joint
        range, or give NaN rows with ``errors="nan"``.
        """
        if errors not in ("raise", "nan"):
            raise ValueError(f"errors must be 'raise' or 'nan', got {errors!r}")
        if split not in ("eq9", "min_change"):
            raise ValueError(f"split must be 'eq9' or 'min_change', got {split!r}")
        t = pose_or_position
        if ((is_float_array(t, (3,)) or is_float_array(t, (4, 4)))
                and (q_prev is None or is_float_array(q_prev, (6,)))):  # one target
            q = _ik.solve_one(t, self.q_home if q_prev is None else q_prev, split)
            if q is not None:
                return q
        target, batch = as_target(pose_or_position, "pose_or_position")
        prev = broadcast_q(self.q_home if q_prev is None else q_prev, "q_prev", target.shape[0])
        q, code = _ik.solve(target, prev, split)
        if errors == "raise":
            _ik.raise_unreachable(code, batch)
        q[code != 0] = np.nan
        return q.reshape((*batch, 6))

    def ik_numeric(self, pose_or_position: object, q0: object = None, *, damping: float = 1e-3,
                   tol: float = 1e-11, max_iterations: int = 200, max_step: float = 0.3,
                   errors: Literal["raise", "nan"] = "raise") -> np.ndarray:
        """Damped-least-squares IK from ``q0`` (default ``q_home``): (..., 3) or (..., 4, 4).

        Converged when the error norm (position [m] + orientation [rad]) is below ``tol``; else
        ``UnreachableError`` (or NaN rows with ``errors="nan"``). The d3/d4 split and, for
        positions, theta5 are whatever the iteration lands on (no redundancy rule).
        """
        if errors not in ("raise", "nan"):
            raise ValueError(f"errors must be 'raise' or 'nan', got {errors!r}")
        for name, v in (("damping", damping), ("tol", tol), ("max_step", max_step)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite positive number, got {v!r}")
        if int(max_iterations) < 1:
            raise ValueError(f"max_iterations must be >= 1, got {max_iterations!r}")
        target, batch = as_target(pose_or_position, "pose_or_position")
        start = broadcast_q(self.q_home if q0 is None else q0, "q0", target.shape[0])
        q, ok = solve_dls(target, start, self.lower, self.upper, damping=damping, tol=tol,
                          max_iterations=int(max_iterations), max_step=max_step)
        if errors == "raise" and not np.all(ok):
            raise UnreachableError(f"ik_numeric did not converge to tol={tol} within "
                                   f"{max_iterations} iterations for {np.sum(~ok)} of "
                                   f"{ok.size} targets")
        q[~ok] = np.nan
        return q.reshape((*batch, 6))

    def jacobian(self, q: object) -> np.ndarray:
        """Geometric Jacobian of the tool frame (..., 6) -> (..., 6, 6).

        Rows: linear velocity of the tool origin [m/s] then angular velocity [rad/s], in the
        base frame; columns: joints (revolute [rad/s], prismatic [m/s]).
        """
        if is_float_array(q, (6,)):
            jac = jacobian_one(q)
            if jac is not None:
                return jac
        q2d, batch = as_batch(q, "q")
        return geometric_jacobian(q2d).reshape((*batch, 6, 6))

    def inverse_dynamics(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """Joint forces tau [N m | N] of Eqs. (10)-(12) (Newton-Euler), gravity included.

        q [rad | m], qd [rad/s | m/s], qdd [rad/s^2 | m/s^2]: (..., 6) each, broadcast together.
        """
        if are_float_vectors(q, qd, qdd, 6):  # one state: no batch machinery
            tau = dynamics.rnea_one(q, qd, qdd)
            if tau is not None:
                return tau
        (q2d, qd2d, qdd2d), batch = _batches(q=q, qd=qd, qdd=qdd)
        return dynamics.rnea(q2d, qd2d, qdd2d).reshape((*batch, 6))

    def mass_matrix(self, q: object) -> np.ndarray:
        """Joint-space inertia matrix M(q) [kg | kg m | kg m^2]: (..., 6) -> (..., 6, 6)."""
        q2d, batch = as_batch(q, "q")
        return dynamics.mass_matrix(q2d).reshape((*batch, 6, 6))

    def gravity(self, q: object) -> np.ndarray:
        """Gravity load g(q) [N m | N]: the joint forces that hold q still, (..., 6)."""
        q2d, batch = as_batch(q, "q")
        zeros = np.zeros_like(q2d)
        return dynamics.rnea(q2d, zeros, zeros).reshape((*batch, 6))

    def coriolis(self, q: object, qd: object) -> np.ndarray:
        """Centrifugal and Coriolis forces C(q, qd) qd [N m | N], (..., 6), without gravity."""
        (q2d, qd2d), batch = _batches(q=q, qd=qd)
        return dynamics.rnea(q2d, qd2d, np.zeros_like(q2d), np.zeros(3)).reshape((*batch, 6))

    def bias(self, q: object, qd: object) -> np.ndarray:
        """h(q, qd) = C(q, qd) qd + g(q) [N m | N], so that tau = M(q) qdd + h(q, qd)."""
        (q2d, qd2d), batch = _batches(q=q, qd=qd)
        return dynamics.rnea(q2d, qd2d, np.zeros_like(q2d)).reshape((*batch, 6))

    def within_limits(self, q: object, tol: float = 0.0) -> np.ndarray:
        """True where every joint of q (..., 6) is inside [lower - tol, upper + tol] (tol >= 0)."""
        if not (np.isfinite(tol) and tol >= 0.0):
            raise ValueError(f"tol must be a finite number >= 0, got {tol!r}")
        q2d, batch = as_batch(q, "q")
        ok = np.all((q2d >= self.lower - tol) & (q2d <= self.upper + tol), axis=-1)
        return ok.reshape(batch)

    @staticmethod
    def urdf_path() -> Path:
        """Standard URDF written from the spec (``assets/redarm.urdf``): urdfdom (Pinocchio),
        yourdfpy and PyBullet read it whole; each capsule is a cylinder and two spheres."""
        return Path(__file__).parent / "assets" / "redarm.urdf"

    @staticmethod
    def pybullet_urdf_path() -> Path:
        """PyBullet URDF written from the spec (``assets/redarm_pybullet.urdf``): exact
        ``<capsule>`` shapes (a PyBullet extension), for the env's PyBullet world."""
        return Path(__file__).parent / "assets" / "redarm_pybullet.urdf"

    @staticmethod
    def mjcf_path() -> Path:
        """MJCF written from the spec (``assets/redarm.xml``) for MuJoCo: native capsules."""
        return Path(__file__).parent / "assets" / "redarm.xml"


def _batches(**arrays: object) -> tuple[tuple[np.ndarray, ...], tuple[int, ...]]:
    """Validate named (..., 6) arrays, broadcast their batch shapes; return (N, 6) arrays."""
    checked = {name: np.asarray(as_batch(a, name)[0].reshape(np.shape(a))) for name, a in
               arrays.items()}
    try:
        shape = np.broadcast_shapes(*(a.shape for a in checked.values()))
    except ValueError:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in checked.items())
        raise ValueError(f"batch shapes do not broadcast: {shapes}") from None
    flat = tuple(np.ascontiguousarray(np.broadcast_to(a, shape).reshape(-1, 6))
                 for a in checked.values())
    return flat, shape[:-1]
