"""The numba cache of the robot kernels, named by a hash of all their sources (``numba_cache``).

The kernels inline or call each other across these modules; numba alone would key each cached
kernel by its own file and load stale machine code after an edit elsewhere. Decorate robot
kernels with ``njit(**options)`` from here (``cache=True`` is implied).
"""

from __future__ import annotations

from pathlib import Path

from redarm_gym.robot.numba_cache import cache_dir, cached_njit

SOURCES = ("trig.py", "vec3.py", "dh_step.py", "dh_rows.py", "validation.py", "kinematics.py",
           "jacobian.py", "rnea_step.py", "rnea_rows.py", "dynamics.py", "ik.py",
           "kernel_cache.py", "numba_cache.py")
njit = cached_njit(cache_dir(Path(__file__).parent, SOURCES, tag="robot"))
