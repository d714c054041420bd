"""Forward kinematics: the modified-DH product of Eq. (1)-(2), batched and compiled.

``link_frames(q)`` returns ^0_iT for i = 1..6 (the DH frames {1}..{6}); ^0_6T is the tool pose of
Eq. (2) in metres. The kernel is a numba loop over configurations, one 3x3 product per joint,
so a batch of configurations costs a few hundred flops each and no temporaries. ``tool_pose``
keeps only the tool frame of each chunk of configurations; ``tool_pose_one`` and
``link_frames_one`` take one float64 configuration (6,) straight to the kernel (the fast path of
``RedArm.fk`` and ``RedArm.link_poses``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from redarm_gym.robot.spec import JOINTS, JointType
from redarm_gym.robot.validation import finite_row
from redarm_gym.robot.vec3 import dh_transform

N_JOINTS = len(JOINTS)
N_FRAMES = N_JOINTS  # frames {1}..{6}; {0} is the identity

# Per joint: a_{i-1}, alpha_{i-1}, constant d_i, constant theta_i, 1.0 if prismatic, then the
# precomputed cos/sin of alpha_{i-1} and of the constant theta_i (so the kernels only evaluate
# trigonometry for the revolute joint variables).
DH_TABLE = np.array(
    [[j.a_prev, j.alpha_prev, j.d, j.theta, float(j.type is JointType.PRISMATIC),
      math.cos(j.alpha_prev), math.sin(j.alpha_prev), math.cos(j.theta), math.sin(j.theta)]
     for j in JOINTS]
)


Frame = tuple[float, float, float, float, float, float, float, float, float, float, float, float]


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def compose(frame: Frame, dh_row: np.ndarray, qi: float) -> Frame:
    """One step of Eq. (1) on scalars: ^0_{i-1}T -> ^0_iT, each as R row by row (9) then p [m].

    ``dh_row`` is row i of ``DH_TABLE``, ``qi`` joint variable i [rad or m]. Every kernel that
    walks the chain (these, the collision kernel's capsule placement) calls this, so the DH
    product and its table exist once; the frame stays in registers.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = frame
    l00, l01, l02, l10, l11, l12, l20, l21, l22, lx, ly, lz = dh_transform(dh_row, qi)
    return (r00 * l00 + r01 * l10 + r02 * l20, r00 * l01 + r01 * l11 + r02 * l21,
            r00 * l02 + r01 * l12 + r02 * l22,
            r10 * l00 + r11 * l10 + r12 * l20, r10 * l01 + r11 * l11 + r12 * l21,
            r10 * l02 + r11 * l12 + r12 * l22,
            r20 * l00 + r21 * l10 + r22 * l20, r20 * l01 + r21 * l11 + r22 * l21,
            r20 * l02 + r21 * l12 + r22 * l22,
            px + r00 * lx + r01 * ly + r02 * lz, py + r10 * lx + r11 * ly + r12 * lz,
            pz + r20 * lx + r21 * ly + r22 * lz)


IDENTITY: Frame = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def _write_frame(f: Frame, o: np.ndarray) -> None:
    """The homogeneous 4x4 matrix of ``f`` into o (4, 4)."""
    o[0, 0], o[0, 1], o[0, 2], o[0, 3] = f[0], f[1], f[2], f[9]
    o[1, 0], o[1, 1], o[1, 2], o[1, 3] = f[3], f[4], f[5], f[10]
    o[2, 0], o[2, 1], o[2, 2], o[2, 3] = f[6], f[7], f[8], f[11]
    o[3, 0], o[3, 1], o[3, 2], o[3, 3] = 0.0, 0.0, 0.0, 1.0


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def chain(q: np.ndarray, k: int, dh: np.ndarray, out: np.ndarray, every: bool) -> Frame:
    """^0_6T of row k of q (N, 6); with ``every`` each ^0_iT also into out[i - 1] (6, 4, 4)."""
    f = IDENTITY
    for i in range(dh.shape[0]):
        f = compose(f, dh[i], q[k, i])
        if every:
            _write_frame(f, out[i])
    return f


# The batch kernels allocate nothing, so they run without numba's reference counting (each view
# would otherwise cost two atomic updates, as much as a DH step).
@numba.njit(cache=True, fastmath=False, nogil=True, _nrt=False)
def _frames_kernel(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> None:
    """Write ^0_iT (i = 1..6) of each row of q (N, 6) into out (N, 6, 4, 4)."""
    for k in range(q.shape[0]):
        chain(q, k, dh, out[k], True)


@numba.njit(cache=True, fastmath=False, nogil=True, _nrt=False)
def _tool_kernel(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> None:
    """Write ^0_6T of each row of q (N, 6) into out (N, 4, 4) (only that frame is written)."""
    for k in range(q.shape[0]):
        _write_frame(chain(q, k, dh, out, False), out[k])


def link_frames(q2d: np.ndarray) -> np.ndarray:
    """^0_iT for i = 1..6 of validated configurations q2d (N, 6) -> (N, 6, 4, 4)."""
    out = np.empty((q2d.shape[0], N_FRAMES, 4, 4))
    _frames_kernel(q2d, DH_TABLE, out)
    return out


def tool_pose(q2d: np.ndarray) -> np.ndarray:
    """^0_6T of validated configurations q2d (N, 6) -> (N, 4, 4)."""
    out = np.empty((q2d.shape[0], 4, 4))
    _tool_kernel(q2d, DH_TABLE, out)
    return out


# --- kernels that keep some of the frames, and one-configuration entry points ----------------
# ``chunk_frames`` runs ``_frames_kernel`` on chunks of FRAMES_CHUNK configurations, so the six
# frames of a chunk stay in cache and only what is returned is written out.
FRAMES_CHUNK = 64


@numba.njit(cache=True, nogil=True)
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
    _frames_kernel(q[k0:k1], dh, frames)
    return k1, frames


@numba.njit(cache=True, nogil=True, _nrt=False)
def _tool_pose_one(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> bool:
    """^0_6T of one configuration q (6,) into out (4, 4); False (out unset) if q is not finite."""
    for i in range(q.shape[0]):
        if not math.isfinite(q[i]):
            return False
    f = IDENTITY
    for i in range(dh.shape[0]):
        f = compose(f, dh[i], q[i])
    _write_frame(f, out)
    return True


@numba.njit(cache=True, nogil=True)
def _link_frames_one(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> bool:
    """^0_iT (i = 1..6) of one configuration q (6,) into out (6, 4, 4); False if not finite."""
    q2d, finite = finite_row(q)
    if finite:
        _frames_kernel(q2d, dh, out.reshape((1, *out.shape)))
    return finite


def tool_pose_one(q: np.ndarray) -> np.ndarray | None:
    """^0_6T (4, 4) of one float64 configuration q (6,), or None if q holds NaN or inf."""
    out = np.empty((4, 4))
    return out if _tool_pose_one(q, DH_TABLE, out) else None


def link_frames_one(q: np.ndarray) -> np.ndarray | None:
    """^0_iT (6, 4, 4) of one float64 configuration q (6,), or None if q holds NaN or inf."""
    out = np.empty((N_FRAMES, 4, 4))
    return out if _link_frames_one(q, DH_TABLE, out) else None
