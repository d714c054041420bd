"""``ClearanceFeatures``: ``IKGoalFeatures`` plus the arm's clearance to each observed obstacle.

Everything is computed from the observation and the arm model (no privileged information):
the joints decoded from ``observation`` place the arm's collision capsules
(``redarm_gym.collision.arm_geometry``); for each obstacle slot, the capsule point nearest to
the obstacle's centre gives a clearance [m] (distance from that point to the sphere or the
axis-aligned box, minus the capsule's radius; an approximation of the true distance, exact for
spheres). Per obstacle, ordered by that clearance (nearest first, so a slot's position in the
observation does not matter):

- present flag; ``tanh(clearance / s)`` for s in ``CLEARANCE_SCALES`` [m];
- the same at the obstacle's centre extrapolated ``LOOKAHEAD`` [s] ahead at its observed velocity;
- the unit vector from the nearest arm point to the obstacle's centre, and the obstacle's
  speed towards that point [m/s] (positive: closing in);
- the clearance's rate of change per joint at that joint's top speed [m/s] (finite
  differences of ``FD_STEP`` of the joint's range), ``tanh``-squashed: which joint motions open
  or close the gap;
- ``tanh(clearance / CLEARANCE_SCALES[0])`` of every capsule.

An empty slot is all zeros except a clearance of ``EMPTY_CLEARANCE`` [m] (far away).

The block depends on ``observation`` only (not on the goals HER relabels), so ``forward``
memoises it per observation row (exact bytes of the float32 row as key, at most
``CACHE_ROWS`` rows, cleared when full; one cache shared by all extractors of a process,
valid because every extractor models the same arm): replay batches revisit the same stored
observations many times, and the actor and both critics see the same batch.
"""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces

from planners.rl.features import IKGoalFeatures
from redarm_gym.collision.arm_geometry import ArmGeometry, arm_geometry
from redarm_gym.envs import observation as layout
from redarm_gym.robot import RedArm

CLEARANCE_SCALES = (0.5, 2.0)  # [m]
LOOKAHEAD = (0.5, 1.0)  # [s]
FD_STEP = 1e-3  # fraction of each joint's range
EMPTY_CLEARANCE = 20.0  # [m]
CACHE_ROWS = 400_000  # memoised obstacle blocks (all extractors of the process)
_BLOCK_CACHE: dict[bytes, np.ndarray] = {}


def _nearest_on_segments(p0: np.ndarray, p1: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Points of segments (B, C, 3) nearest to centres (B, K, 3): (B, C, K, 3)."""
    d = (p1 - p0)[:, :, None, :]
    rel = c[:, None, :, :] - p0[:, :, None, :]
    t = np.clip(np.sum(rel * d, axis=-1) / np.maximum(np.sum(d * d, axis=-1), 1e-12), 0.0, 1.0)
    return p0[:, :, None, :] + t[..., None] * d


def _clearances(capsules: np.ndarray, radius: np.ndarray, centre: np.ndarray,
                half: np.ndarray, is_box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clearance (B, C, K) [m] of capsules (B, C, 6) to obstacles, and the nearest points."""
    p = _nearest_on_segments(capsules[..., :3], capsules[..., 3:], centre)
    rel = p - centre[:, None, :, :]
    box = np.linalg.norm(np.maximum(np.abs(rel) - half[:, None, :, :], 0.0), axis=-1)
    sphere = np.linalg.norm(rel, axis=-1) - half[:, None, :, 0]
    dist = np.where(is_box[:, None, :], box, sphere)
    return dist - radius[None, :, None], p


def decode_slots(obs: np.ndarray, arm: RedArm, k_slots: int) -> tuple[np.ndarray, ...]:
    """Joints (B, 6) [rad|m] and the first ``k_slots`` obstacle slots of flat observations
    (B, n): present (B, K), is_box (B, K), centre (B, K, 3) [m], velocity (B, K, 3) [m/s],
    half extents (B, K, 3) [m]."""
    b = obs.shape[0]
    q, _, _ = layout.decode_robot(np.clip(obs[:, : layout.N_ROBOT], -1.0, 1.0), arm.lower,
                                  arm.upper, arm.max_velocity)
    slots = obs[:, layout.N_ROBOT:layout.N_ROBOT + layout.SLOT_SIZE * k_slots]
    slots = slots.reshape(b, k_slots, layout.SLOT_SIZE)
    return (q, slots[:, :, 0] > 0.5, slots[:, :, 1] > 0.5, slots[:, :, 2:5] * layout.POSITION_SCALE,
            slots[:, :, 5:8] * layout.VELOCITY_SCALE, slots[:, :, 8:11] * layout.POSITION_SCALE)


def slot_clearances(obs: np.ndarray, arm: RedArm, geometry: ArmGeometry) -> np.ndarray:
    """(B, K) clearance [m] of the arm to each obstacle slot of flat observations (B, n) (the
    same approximation as the features'; ``inf`` for an empty slot)."""
    k_slots = (obs.shape[1] - layout.N_ROBOT) // layout.SLOT_SIZE
    q, present, is_box, centre, _, half = decode_slots(obs, arm, k_slots)
    if k_slots == 0:
        return np.zeros((obs.shape[0], 0))
    caps = geometry.capsules_in_world(q)
    clear = _clearances(caps, geometry.radius, centre, half, is_box)[0].min(axis=1)
    return np.where(present, clear, np.inf)


class ClearanceFeatures(IKGoalFeatures):
    """Flat features: :class:`IKGoalFeatures` then the obstacle block of the module docstring."""

    PER_OBSTACLE_FIXED = 1 + len(CLEARANCE_SCALES) + len(LOOKAHEAD) + 3 + 1 + 6

    def __init__(self, observation_space: spaces.Dict, **kwargs: float) -> None:
        super().__init__(observation_space, **kwargs)
        self.geometry = arm_geometry()
        n_obs = int(spaces.flatdim(observation_space["observation"]))
        self.n_slots = (n_obs - layout.N_ROBOT) // layout.SLOT_SIZE
        self.per_obstacle = self.PER_OBSTACLE_FIXED + self.geometry.n_capsules
        self._features_dim += self.n_slots * self.per_obstacle

    def cached_obstacle_block(self, obs: np.ndarray) -> np.ndarray:
        """:meth:`obstacle_block` of float32 rows (B, n), memoised per row (module docstring)."""
        rows = np.ascontiguousarray(obs, dtype=np.float32)
        keys = [r.tobytes() for r in rows]
        cache = _BLOCK_CACHE
        missing = [i for i, k in enumerate(keys) if k not in cache]
        if missing:
            if len(cache) + len(missing) > CACHE_ROWS:
                cache.clear()
            fresh = self.obstacle_block(rows[missing].astype(np.float64))
            for i, block in zip(missing, fresh, strict=True):
                cache[keys[i]] = block
        width = self.n_slots * self.per_obstacle
        if not keys:
            return np.zeros((0, width))
        return np.stack([cache[k] for k in keys])

    def obstacle_block(self, obs: np.ndarray) -> np.ndarray:
        """(B, n_slots * per_obstacle) float64 features of flat observations (B, n)."""
        arm, g = self.arm, self.geometry
        b, k_slots = obs.shape[0], self.n_slots
        if k_slots == 0:
            return np.zeros((b, 0))
        q, present, is_box, centre, vel, half = decode_slots(obs, arm, k_slots)
        step = FD_STEP * (arm.upper - arm.lower)
        configs = np.concatenate([q[None], q[None] + np.eye(6)[:, None, :] * step[:, None, None]])
        caps = g.capsules_in_world(configs.reshape(-1, 6)).reshape(7, b, g.n_capsules, 6)
        clear, nearest = _clearances(caps[0], g.radius, centre, half, is_box)
        d_min = clear.min(axis=1)  # (B, K)
        arg = clear.argmin(axis=1)  # (B, K) nearest capsule
        rows, cols = np.arange(b)[:, None], np.arange(k_slots)[None, :]
        point = nearest[rows, arg, cols]  # (B, K, 3)
        to_obs = centre - point
        unit = to_obs / np.maximum(np.linalg.norm(to_obs, axis=-1, keepdims=True), 1e-9)
        closing = -np.sum(vel * unit, axis=-1)
        grads = []
        for j in range(6):
            dj = _clearances(caps[1 + j], g.radius, centre, half, is_box)[0].min(axis=1)
            grads.append((dj - d_min) / step[j] * arm.max_velocity[j])
        grad = np.tanh(np.stack(grads, axis=-1))  # (B, K, 6) [m/s], squashed
        ahead = [_clearances(caps[0], g.radius, centre + vel * t, half, is_box)[0].min(axis=1)
                 for t in LOOKAHEAD]
        d_min = np.where(present, d_min, EMPTY_CLEARANCE)
        mask = present[..., None]
        block = np.concatenate([
            mask.astype(np.float64),
            np.stack([np.tanh(d_min / s) for s in CLEARANCE_SCALES], axis=-1),
            np.stack([np.tanh(np.where(present, a, EMPTY_CLEARANCE) / CLEARANCE_SCALES[0])
                      for a in ahead], axis=-1),
            np.where(mask, unit, 0.0), np.where(present, closing, 0.0)[..., None],
            np.where(mask, grad, 0.0),
            np.where(mask, np.tanh(clear / CLEARANCE_SCALES[0]).transpose(0, 2, 1), 1.0),
        ], axis=-1)  # (B, K, per_obstacle)
        order = np.argsort(d_min, axis=1, kind="stable")
        return block[rows, order].reshape(b, -1)

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        base = super().forward(observations)
        obs = observations["observation"].flatten(1)
        block = self.cached_obstacle_block(obs.detach().cpu().numpy())
        return torch.cat([base, torch.as_tensor(block, dtype=base.dtype, device=base.device)],
                         dim=1)
