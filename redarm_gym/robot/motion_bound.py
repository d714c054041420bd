"""How far any point of the arm can move per unit of joint motion: the joint-to-Cartesian bound.

For a revolute joint j, every point p of the links it moves has |dp/dtheta_j| = |z_j x (p - o_j)|
<= |p - o_j|, bounded by the triangle inequality over the DH translations (prismatic joints at
their largest extension) plus the capsule's own extent; for a prismatic joint the bound is 1.
A joint-space motion dq therefore moves every point of the arm's collision capsules (hence the
tool) by at most ``joint_motion_bound(...) @ |dq|`` [m], and a joint velocity qd moves it at
most ``joint_motion_bound(...) @ |qd|`` [m/s]. Derived from ``spec`` alone.
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot import spec

LOWER = np.array([j.lower for j in spec.JOINTS])
UPPER = np.array([j.upper for j in spec.JOINTS])


def joint_motion_bound(lower: np.ndarray = LOWER, upper: np.ndarray = UPPER) -> np.ndarray:
    """w (6,): the largest speed of any point of the arm [m/s] per unit joint rate [rad/s] or
    [m/s], valid for configurations inside [lower, upper] (rad or m)."""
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


MOTION_BOUND = joint_motion_bound()
"""``joint_motion_bound`` over the spec's joint limits: (6,) [m/rad] and [m/m]."""
MOTION_BOUND.setflags(write=False)

MAX_POINT_SPEED = float(MOTION_BOUND @ np.array([j.max_velocity for j in spec.JOINTS]))
"""Largest speed [m/s] of any point of the arm with every joint at its velocity limit."""
