"""Conservative motion check of a straight joint-space segment.

Guarantee. Along q(s) = q_a + s (q_b - q_a), s in [0, 1], every point of the arm moves at most
D = sum_j w_j |q_b,j - q_a,j| [m], where for a revolute joint j, w_j bounds the distance of any
point of the links it moves from its axis (|dp/dtheta_j| = |z_j x (p - o_j)| <= |p - o_j|, bounded
by the triangle inequality over the DH translations with prismatic joints at their largest
extension, plus the capsule's own extent), and for a prismatic joint w_j = 1. With moving
obstacles at t(s) = t_a + s (t_b - t_a), each moves at most v_max |t_b - t_a|. Every pair
distance, hence the clearance c(s), is therefore Lipschitz in s with L = D + v_max |t_b - t_a|
(a rigid motion common to two links does not change their distance, so self pairs obey the same
bound). On an interval [s0, s1] with end clearances c0, c1 >= 0:
    min c >= (c0 + c1 - L (s1 - s0)) / 2,
so the interval is free when that bound is > 0. Otherwise it is bisected (compiled and depth
first with static obstacles, ``kernel.edge_kernel``; breadth first with one batched clearance query
per level when obstacles move). The prismatic extensions in w are those of the joint limits, or
of the segment's ends when they lie beyond the limits. The segment is reported in collision if a
sample has c < 0, or if an interval whose displacement bound L (s1 - s0) is below ``resolution``
[m] cannot be proven free (the arm is then within ``resolution`` of contact), or after
``max_samples`` samples.
``edge_in_collision`` == False is therefore a proof that the segment is collision-free.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from redarm_gym.collision.errors import CollisionQueryError
from redarm_gym.collision.obstacles import MovingObstacle
from redarm_gym.robot import spec

if TYPE_CHECKING:  # pragma: no cover
    from redarm_gym.collision.checker import CollisionChecker
    from redarm_gym.collision.obstacles import Obstacle
    from redarm_gym.robot import RedArm


def joint_displacement_weights(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """w (6,): max Cartesian speed [m/rad] or [m/m] of any arm point per unit joint rate."""
    links = (spec.BASE, *spec.LINKS)
    # largest extent of each link's capsules about its own frame origin [m]
    extent = np.array([
        max((max(np.linalg.norm(c.p0), np.linalg.norm(c.p1)) + c.radius for c in link.capsules),
            default=0.0)
        for link in links
    ])
    # |translation| of A_l (frame {l-1} -> {l}) at its largest, l = 1..6
    step = np.empty(len(spec.JOINTS))
    for i, j in enumerate(spec.JOINTS):
        d = max(abs(lower[i]), abs(upper[i])) if j.type is spec.JointType.PRISMATIC else abs(j.d)
        step[i] = np.hypot(j.a_prev, d)
    w = np.empty(len(spec.JOINTS))
    for j, joint in enumerate(spec.JOINTS):
        if joint.type is spec.JointType.PRISMATIC:
            w[j] = 1.0
            continue
        frame = j + 1  # joint j+1 (1-based) turns about z of frame {j+1}, through its origin
        w[j] = max(step[frame:i].sum() + extent[i] for i in range(frame, len(links)))
    return w


@dataclass(frozen=True)
class EdgeBound:
    """Displacement weights and the stopping rules of the segment check."""

    weights: np.ndarray  # (6,) see ``joint_displacement_weights``
    resolution: float = 1e-3  # [m]
    max_samples: int = 200_000

    lower: np.ndarray | None = None  # (6,) joint range the weights are valid for
    upper: np.ndarray | None = None

    @classmethod
    def from_spec(cls, arm: RedArm) -> EdgeBound:
        """The bound for ``arm``'s joint limits: weights [m/rad] (revolute) and [m/m]
        (prismatic) from ``joint_displacement_weights``, valid for segments inside
        [``arm.lower``, ``arm.upper``] (``weights_for`` widens them otherwise); the default
        ``resolution`` (1 mm) and ``max_samples``."""
        lower, upper = np.asarray(arm.lower), np.asarray(arm.upper)
        return cls(weights=joint_displacement_weights(lower, upper), lower=lower, upper=upper)

    def weights_for(self, ends: np.ndarray) -> np.ndarray:
        """The weights, recomputed over a wider range if the ends (2, 6) leave the limits."""
        if self.lower is None or self.upper is None:
            return self.weights
        lo, hi = ends.min(axis=0), ends.max(axis=0)
        if np.all(lo >= self.lower) and np.all(hi <= self.upper):
            return self.weights
        return joint_displacement_weights(np.minimum(lo, self.lower), np.maximum(hi, self.upper))

    def segment_in_collision(self, checker: CollisionChecker, q_a: object, q_b: object,
                             obstacles: Sequence[Obstacle],
                             times: tuple[float, float] | None, compiled: bool = True) -> bool:
        """See the module docstring. Without moving obstacles the bisection runs compiled
        (depth first, ``kernel.edge_kernel``) unless ``compiled=False``; with them it runs here
        breadth first, one batched clearance query per level. Both apply the same rule."""
        try:
            ends = np.array((q_a, q_b), dtype=np.float64)
        except ValueError:
            ends = np.empty(0)
        if ends.shape != (2, 6):
            raise CollisionQueryError(
                f"q_a and q_b must have shape (6,), got {np.shape(q_a)} and {np.shape(q_b)}"
            )
        if not np.isfinite(ends).all():
            raise CollisionQueryError("q_a or q_b contains NaN or inf values")
        qa, qb = ends[0], ends[1]
        weights = self.weights_for(ends)
        moving = any(isinstance(o, MovingObstacle) for o in obstacles)
        if compiled and not moving:
            return checker.static_edge_in_collision(qa, qb, obstacles, weights,
                                                    self.resolution, self.max_samples)
        if times is None:
            if moving:
                raise CollisionQueryError("times=(t_a, t_b) is required with MovingObstacle")
            t_a = t_b = 0.0
        else:
            tt = np.asarray(times, dtype=np.float64)
            if tt.shape != (2,) or not np.isfinite(tt).all():
                raise CollisionQueryError(f"times must be (t_a, t_b), got {times!r}")
            t_a, t_b = float(tt[0]), float(tt[1])
        v_max = max((o.max_speed for o in obstacles if isinstance(o, MovingObstacle)),
                    default=0.0)
        lipschitz = float(weights @ np.abs(qb - qa)) + v_max * abs(t_b - t_a)

        def clearance(s: np.ndarray) -> np.ndarray:
            q = qa + s[:, None] * (qb - qa)
            t = t_a + s * (t_b - t_a) if moving else None
            return checker.clearance(q, obstacles, times=t)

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
            if np.any(lipschitz * width < self.resolution) or samples > self.max_samples:
                return True
            sm = 0.5 * (s0 + s1)
            cm = clearance(sm)
            samples += sm.size
            if np.any(cm < 0.0):
                return True
            s0, s1 = np.concatenate([s0, sm]), np.concatenate([sm, s1])
            c0, c1 = np.concatenate([c0, cm]), np.concatenate([cm, c1])
        return False
