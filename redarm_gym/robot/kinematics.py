"""Forward kinematics: the modified-DH product of Eq. (1)-(2), batched and compiled.

``link_frames(q)`` returns ^0_iT for i = 1..6 (the DH frames {1}..{6}); ^0_6T is the tool pose of
Eq. (2) in metres. The batch kernels walk the chain over chunks of configurations at once
(``dh_rows``: vectorised, no temporaries beyond one scratch array); ``tool_pose`` writes only the
tool frame. ``tool_pose_one`` and ``link_frames_one`` take one float64 configuration (6,)
straight to the scalar chain (``dh_step``; the fast path of ``RedArm.fk`` and
``RedArm.link_poses``): the same bits as the batch.
"""

from __future__ import annotations

import math

import numpy as np

from redarm_gym.robot import dh_rows
from redarm_gym.robot.dh_rows import FRAME, compose_rows, load_chunk, save_frame, saved_row
from redarm_gym.robot.dh_step import Frame, compose, first_frame
from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.spec import JOINTS, JointType
from redarm_gym.robot.validation import finite_row

N_JOINTS = len(JOINTS)
N_FRAMES = N_JOINTS  # frames {1}..{6}; {0} is the identity



def exact_cos_sin(angle: float) -> tuple[float, float]:
    """(cos, sin) of a constant angle [rad]; exactly 0 and +-1 at multiples of 90 deg (where
    ``math`` leaves ~6e-17 for the rounding of pi / 2), so the DH step can skip those terms."""
    quarter = round(angle / (math.pi / 2))
    if abs(angle - quarter * (math.pi / 2)) <= 4.0 * math.ulp(max(abs(angle), 1.0)):
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[quarter % 4]
    return math.cos(angle), math.sin(angle)


# Per joint: a_{i-1}, alpha_{i-1}, constant d_i, constant theta_i, 1.0 if prismatic, then the
# precomputed cos/sin of alpha_{i-1} and of the constant theta_i (so the kernels only evaluate
# trigonometry for the revolute joint variables).
DH_TABLE = np.array(
    [[j.a_prev, j.alpha_prev, j.d, j.theta, float(j.type is JointType.PRISMATIC),
      *exact_cos_sin(j.alpha_prev), *exact_cos_sin(j.theta)] for j in JOINTS]
)


@njit(fastmath=False, nogil=True, inline="always")
def _write_frame(f: Frame, o: np.ndarray) -> None:
    """The homogeneous 4x4 matrix of ``f`` into o (4, 4)."""
    o[0, 0], o[0, 1], o[0, 2], o[0, 3] = f[0], f[1], f[2], f[9]
    o[1, 0], o[1, 1], o[1, 2], o[1, 3] = f[3], f[4], f[5], f[10]
    o[2, 0], o[2, 1], o[2, 2], o[2, 3] = f[6], f[7], f[8], f[11]
    o[3, 0], o[3, 1], o[3, 2], o[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(fastmath=False, nogil=True, inline="always")
def _write_rows(rows: np.ndarray, r: int, k: int, o: np.ndarray) -> None:
    """The frame in rows r..r+11 of a chunk's scratch (``dh_rows``), configuration k, into
    o (4, 4)."""
    o[0, 0], o[0, 1], o[0, 2] = rows[r, k], rows[r + 1, k], rows[r + 2, k]
    o[1, 0], o[1, 1], o[1, 2] = rows[r + 3, k], rows[r + 4, k], rows[r + 5, k]
    o[2, 0], o[2, 1], o[2, 2] = rows[r + 6, k], rows[r + 7, k], rows[r + 8, k]
    o[0, 3], o[1, 3], o[2, 3] = rows[r + 9, k], rows[r + 10, k], rows[r + 11, k]
    o[3, 0], o[3, 1], o[3, 2], o[3, 3] = 0.0, 0.0, 0.0, 1.0


# The batch kernels allocate nothing, so they run without numba's reference counting (each view
# would otherwise cost two atomic updates).
@njit(fastmath=False, nogil=True, _nrt=False)
def _frames_kernel(q: np.ndarray, dh: np.ndarray, rows: np.ndarray, out: np.ndarray) -> None:
    """Write ^0_iT (i = 1..6) of each row of q (N, 6) into out (N, 6, 4, 4), or only ^0_6T if
    out is (N, 1, 4, 4); rows is ``dh_rows.scratch()``."""
    n, chunk, every = q.shape[0], rows.shape[1], out.shape[1] > 1
    for k0 in range(0, n, chunk):
        k1 = min(k0 + chunk, n)
        load_chunk(q, k0, k1, dh, rows)
        for i in range(dh.shape[0]):
            compose_rows(rows, i, dh[i], k1 - k0)
            if every:
                save_frame(rows, i + 1, k1 - k0)
        for k in range(k0, k1):
            if every:
                for i in range(dh.shape[0]):
                    _write_rows(rows, saved_row(i + 1), k - k0, out[k, i])
            else:
                _write_rows(rows, FRAME, k - k0, out[k, 0])


def link_frames(q2d: np.ndarray) -> np.ndarray:
    """^0_iT for i = 1..6 of validated configurations q2d (N, 6) -> (N, 6, 4, 4)."""
    out = np.empty((q2d.shape[0], N_FRAMES, 4, 4))
    _frames_kernel(q2d, DH_TABLE, dh_rows.scratch(), out)
    return out


def tool_pose(q2d: np.ndarray) -> np.ndarray:
    """^0_6T of validated configurations q2d (N, 6) -> (N, 4, 4)."""
    out = np.empty((q2d.shape[0], 1, 4, 4))
    _frames_kernel(q2d, DH_TABLE, dh_rows.scratch(), out)
    return out.reshape((q2d.shape[0], 4, 4))


# --- kernels that keep some of the frames, and one-configuration entry points ----------------
# ``chunk_frames`` runs ``_frames_kernel`` on chunks of FRAMES_CHUNK configurations, so the six
# frames of a chunk stay in cache and only what is returned is written out.
FRAMES_CHUNK = 64


@njit(nogil=True)
def chunk_frames(q: np.ndarray, dh: np.ndarray, k0: int, frames: np.ndarray | None
                 ) -> tuple[int, np.ndarray]:
    """The DH frames of rows k0..k1-1 of q (N, 6) in frames[: k1 - k0], k1 = min(k0 + chunk, N).

    ``frames`` is the buffer of the previous chunk, or None at k0 = 0 (then allocated); returns
    k1 and the buffer.
    """
    n = q.shape[0]
    if frames is None:
        frames = np.empty((min(n, FRAMES_CHUNK), dh.shape[0], 4, 4))
    k1 = min(k0 + FRAMES_CHUNK, n)
    _frames_kernel(q[k0:k1], dh, np.empty((dh_rows.N_ROWS, FRAMES_CHUNK)), frames)
    return k1, frames


@njit(nogil=True, _nrt=False)
def _tool_pose_one(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> bool:
    """^0_6T of one configuration q (6,) into out (4, 4); False (out unset) if q is not finite."""
    for i in range(q.shape[0]):
        if not math.isfinite(q[i]):
            return False
    f = first_frame(dh[0], q[0])
    for i in range(1, dh.shape[0]):
        f = compose(f, dh[i], q[i])
    _write_frame(f, out)
    return True


@njit(nogil=True)
def _link_frames_one(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> bool:
    """^0_iT (i = 1..6) of one configuration q (6,) into out (6, 4, 4); False if not finite."""
    q2d, finite = finite_row(q)
    if finite:
        f = first_frame(dh[0], q2d[0, 0])
        _write_frame(f, out[0])
        for i in range(1, dh.shape[0]):
            f = compose(f, dh[i], q2d[0, i])
            _write_frame(f, out[i])
    return finite


def tool_pose_one(q: np.ndarray) -> np.ndarray | None:
    """^0_6T (4, 4) of one float64 configuration q (6,), or None if q holds NaN or inf."""
    out = np.empty((4, 4))
    return out if _tool_pose_one(q, DH_TABLE, out) else None


def link_frames_one(q: np.ndarray) -> np.ndarray | None:
    """^0_iT (6, 4, 4) of one float64 configuration q (6,), or None if q holds NaN or inf."""
    out = np.empty((N_FRAMES, 4, 4))
    return out if _link_frames_one(q, DH_TABLE, out) else None
