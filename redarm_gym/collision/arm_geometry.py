"""The arm's collision capsules from ``spec.BASE``/``spec.LINKS`` as flat arrays for the kernels.

Capsule k belongs to link ``link[k]`` (0 = base, fixed; 1..6 = DH frame {1}..{6}) and is the
set of points within ``radius[k]`` [m] of the segment ``p0[k]``-``p1[k]`` given in that link's
frame. Self-collision is checked between capsules of different links whose link pair is not in
``spec.SELF_COLLISION_EXCLUDED``; the floor (z = 0) against capsules of links not in
``spec.FLOOR_EXCLUDED``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from redarm_gym.collision import kernel
from redarm_gym.robot import spec
from redarm_gym.robot.kinematics import DH_TABLE


@dataclass(frozen=True)
class ArmGeometry:
    """Capsules of the arm in their link frames and the pair lists the checker uses."""

    link: np.ndarray  # (C,) int64, link index of each capsule
    p0: np.ndarray  # (C, 3) [m] segment start, link frame
    p1: np.ndarray  # (C, 3) [m] segment end, link frame
    radius: np.ndarray  # (C,) [m]
    floor_capsules: np.ndarray  # (F,) int64, capsules checked against the floor
    self_pairs: np.ndarray  # (P, 2) int64, capsule pairs checked for self-collision
    local: np.ndarray  # (C, 6) [m] (p0, p1) side by side, C-contiguous, for the kernels

    @property
    def n_capsules(self) -> int:
        return int(self.link.shape[0])

    def capsules_in_world(self, q2d: np.ndarray) -> np.ndarray:
        """World capsule segments (N, C, 6) = (p0, p1) [m] of configurations q2d (N, 6).

        ``q2d`` must be validated (finite float64); ``CollisionChecker.capsules_in_world`` is the
        checked, any-batch-shape version.
        """
        q2d = np.ascontiguousarray(q2d, dtype=np.float64)
        out = np.empty((q2d.shape[0], self.n_capsules, 6))
        kernel.place_capsules_batch(q2d, DH_TABLE, self.link, self.local, out)
        return out


def arm_geometry() -> ArmGeometry:
    """Collect the capsules and pair lists of ``spec`` (the single source of truth)."""
    links, p0, p1, radius = [], [], [], []  # sorted by link, as the kernel requires
    for index, link in enumerate((spec.BASE, *spec.LINKS)):
        for cap in link.capsules:
            links.append(index)
            p0.append(cap.p0)
            p1.append(cap.p1)
            radius.append(cap.radius)
    link_arr = np.array(links, dtype=np.int64)
    p0_arr, p1_arr = np.array(p0, dtype=np.float64), np.array(p1, dtype=np.float64)
    floor = [k for k, li in enumerate(links) if li not in spec.FLOOR_EXCLUDED]
    pairs = [
        (a, b)
        for a, b in itertools.combinations(range(len(links)), 2)
        if links[a] != links[b] and (links[a], links[b]) not in spec.SELF_COLLISION_EXCLUDED
    ]
    return ArmGeometry(
        link=link_arr,
        p0=p0_arr,
        p1=p1_arr,
        radius=np.array(radius, dtype=np.float64),
        floor_capsules=np.array(floor, dtype=np.int64),
        self_pairs=np.array(pairs, dtype=np.int64).reshape(-1, 2),
        local=np.ascontiguousarray(np.concatenate([p0_arr, p1_arr], axis=1)),
    )
