"""Conservative motion check of a straight joint-space segment.

Guarantee. Along q(s) = q_a + s (q_b - q_a), s in [0, 1], every point of the arm moves at most
D = sum_j w_j |q_b,j - q_a,j| [m], w = ``robot.motion_bound.joint_motion_bound`` (the largest
speed of any point of the arm per unit joint rate). With moving obstacles at
t(s) = t_a + s (t_b - t_a), each moves at most v_max |t_b - t_a|. Every pair distance, hence the
clearance c(s), is therefore Lipschitz in s with L = D + v_max |t_b - t_a| (a rigid motion common
to two links does not change their distance, so self pairs obey the same bound). On an interval
[s0, s1] with end clearances c0, c1 >= 0:
    min c >= (c0 + c1 - L (s1 - s0)) / 2,
so the interval is free when that bound is > 0. Otherwise it is bisected (compiled and depth
first with static obstacles, ``kernel.edge_kernel``; breadth first with one batched clearance
query per level when obstacles move, ``bisect_segment``). The prismatic extensions in w are those
of the joint limits, or of the segment's ends when they lie beyond the limits. The segment is
reported in collision if a sample has c < 0, or if an interval whose displacement bound
L (s1 - s0) is below ``resolution`` [m] cannot be proven free (the arm is then within
``resolution`` of contact), or after ``max_samples`` samples.
``edge_in_collision`` == False is therefore a proof that the segment is collision-free.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from redarm_gym.collision.errors import CollisionQueryError
from redarm_gym.robot.motion_bound import joint_motion_bound


@dataclass(frozen=True)
class EdgeBound:
    """Displacement weights and the stopping rules of the segment check."""

    weights: np.ndarray  # (6,) [m/rad | m/m], see ``robot.motion_bound``
    resolution: float = 1e-3  # [m]
    max_samples: int = 200_000

    lower: np.ndarray | None = None  # (6,) joint range the weights are valid for
    upper: np.ndarray | None = None

    @classmethod
    def for_limits(cls, lower: object, upper: object) -> EdgeBound:
        """The bound for joint limits [lower, upper] (rad or m): ``joint_motion_bound`` over
        them (``weights_for`` widens it for segments beyond), the default ``resolution`` (1 mm)
        and ``max_samples``."""
        lower, upper = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
        return cls(weights=joint_motion_bound(lower, upper), lower=lower, upper=upper)

    def weights_for(self, ends: np.ndarray) -> np.ndarray:
        """The weights, recomputed over a wider range if the ends (2, 6) leave the limits."""
        if self.lower is None or self.upper is None:
            return self.weights
        lo, hi = ends.min(axis=0), ends.max(axis=0)
        if np.all(lo >= self.lower) and np.all(hi <= self.upper):
            return self.weights
        return joint_motion_bound(np.minimum(lo, self.lower), np.maximum(hi, self.upper))


def segment_ends(q_a: object, q_b: object) -> np.ndarray:
    """The ends (2, 6) of a segment as float64; ``CollisionQueryError`` for a wrong shape or
    NaN/inf."""
    try:
        ends = np.array((q_a, q_b), dtype=np.float64)
    except (ValueError, TypeError):
        ends = np.empty(0)
    if ends.shape != (2, 6):
        raise CollisionQueryError(
            f"q_a and q_b must have shape (6,), got {np.shape(q_a)} and {np.shape(q_b)}"
        )
    if not np.isfinite(ends).all():
        raise CollisionQueryError("q_a or q_b contains NaN or inf values")
    return ends


def segment_times(times: object) -> tuple[float, float]:
    """(t_a, t_b) [s] from ``times``; ``CollisionQueryError`` unless two finite numbers."""
    tt = np.asarray(times, dtype=np.float64)
    if tt.shape != (2,) or not np.isfinite(tt).all():
        raise CollisionQueryError(f"times must be (t_a, t_b), got {times!r}")
    return float(tt[0]), float(tt[1])


def bisect_segment(clearance: Callable[[np.ndarray], np.ndarray], lipschitz: float,
                   resolution: float, max_samples: int) -> bool:
    """The bisection of the module docstring, breadth first: True = not proven free.

    ``clearance(s)`` gives c (n,) [m] at segment parameters s (n,) in [0, 1]; ``lipschitz`` [m]
    bounds |dc/ds|.
    """
    s0 = np.array([0.0])
    s1 = np.array([1.0])
    ends = clearance(np.array([0.0, 1.0]))
    c0, c1 = ends[:1], ends[1:]
    if np.any(ends < 0.0):
        return True
    samples = 2
    while s0.size:
        width = s1 - s0
        open_ = 0.5 * (c0 + c1 - lipschitz * width) <= 0.0
        s0, s1, c0, c1, width = s0[open_], s1[open_], c0[open_], c1[open_], width[open_]
        if not s0.size:
            return False
        if np.any(lipschitz * width < resolution) or samples > max_samples:
            return True
        sm = 0.5 * (s0 + s1)
        cm = clearance(sm)
        samples += sm.size
        if np.any(cm < 0.0):
            return True
        s0, s1 = np.concatenate([s0, sm]), np.concatenate([sm, s1])
        c0, c1 = np.concatenate([c0, cm]), np.concatenate([cm, c1])
    return False
