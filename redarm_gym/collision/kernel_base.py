"""What every compiled collision module shares: the numba cache, the kernels' constants and
the arrays they read.

The kernels compile in functions of the sources of ``CACHED_SOURCES`` (paths relative to this
directory): the cache directory is named by a hash of all of them (``robot.numba_cache``).
"""
from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from redarm_gym.robot.numba_cache import cache_dir, cached_njit

CACHED_SOURCES = ("kernel.py", "kernel_base.py", "placement.py", "obstacle_tests.py",
                  "chunked.py", "flat.py", "views.py", "distance.py", "bvh.py",
                  "../robot/dh_step.py", "../robot/dh_rows.py", "../robot/trig.py",
                  "../robot/vec3.py", "../robot/kernel_cache.py", "../robot/numba_cache.py")
CACHE_DIR = cache_dir(Path(__file__).parent, CACHED_SOURCES)
njit = cached_njit(CACHE_DIR)

REACH_SLACK = 1e-9  # [m] added to the bounding-sphere radii: covers the rounding of placing them
PLACE_CHUNK_MIN = 8  # configurations from which ``query_kernel`` places them by chunks
TREE_MIN_OBSTACLES = 8  # below this, a flat loop of per-pair AABB tests beats the traversal
MODE_ANY = 0
MODE_MIN = 1
SPHERE = 0
BOX = 1


class ArmArrays(NamedTuple):
    """The arm as the kernels read it (all C-contiguous; C capsules sorted by link)."""

    dh: np.ndarray  # (6, 9) ``robot.kinematics.DH_TABLE``
    cap_link: np.ndarray  # (C,) int64 link of each capsule (0 = base, i = DH frame {i})
    cap_local: np.ndarray  # (C, 6) [m] segment (p0, p1) in the link frame
    cap_r: np.ndarray  # (C,) [m] radius
    floor_caps: np.ndarray  # (F,) int64 capsules checked against the floor z = 0
    self_pairs: np.ndarray  # (P, 2) int64 capsule pairs checked for self-collision
    tree_child: np.ndarray  # (2C - 1, 2) int64 AABB tree over the capsules (``bvh``)
    tree_prim: np.ndarray  # (2C - 1,) int64
    walls: np.ndarray  # (2, 3) [m] workspace (low, high), +-inf where there is no wall


class ObstacleArrays(NamedTuple):
    """The geometry of M obstacles that does not move (their centres are passed apart)."""

    kind: np.ndarray  # (M,) int64 ``SPHERE`` or ``BOX``
    rot: np.ndarray  # (M, 3, 3) box rotation (identity for spheres)
    half: np.ndarray  # (M, 3) [m] box half extents; a sphere's radius in [m, 0]
    ext: np.ndarray  # (M, 3) [m] half extents of the axis-aligned box around the obstacle
    tree_child: np.ndarray  # (2M - 1, 2) int64 AABB tree over the obstacles (``bvh``)
    tree_prim: np.ndarray  # (2M - 1,) int64


class Scratch(NamedTuple):
    """Working arrays of ``query_core`` for one arm and M obstacles (``scratch``)."""

    world: np.ndarray  # (C, 6) [m] placed capsules
    mid: np.ndarray  # (C, 3) [m] capsule midpoints
    reach: np.ndarray  # (C,) [m] bounding-sphere radii
    cap_lo: np.ndarray  # (C, 3) [m] capsule AABBs
    cap_hi: np.ndarray
    a_lo: np.ndarray  # (2C - 1, 3) [m] arm tree node boxes
    a_hi: np.ndarray
    o_lo: np.ndarray  # (max(2M - 1, 1), 3) [m] obstacle tree node boxes
    o_hi: np.ndarray
    prim_lo: np.ndarray  # (max(M, 1), 3) [m] obstacle AABBs
    prim_hi: np.ndarray
    stack_a: np.ndarray  # (2C + 2M + 7,) int64 dual-tree traversal stack
    stack_o: np.ndarray
    chain: np.ndarray  # (robot.dh_rows.N_ROWS, P) the DH chain of a chunk of P configurations
    placed: np.ndarray  # (6C, P) [m] their capsules (``place_chunk``); P = 0: one at a time
    lanes: np.ndarray  # (chunked.lane_rows(C), P) the chunk's per-configuration values
