"""The observation layout of ``redarm_gym/Avoid-v0``: one place builds and decodes it.

``observation`` (float32, length ``15 + 11 * n_obstacles``), all entries normalised:

==========  ===========================================================================
slice       content
==========  ===========================================================================
0:6         joint positions, ``2 (q - lower) / (upper - lower) - 1``, in [-1, 1]
6:12        joint velocities, ``qd / max_velocity``, in [-1, 1]
12:15       tool position in the base frame / ``POSITION_SCALE`` (10 m)
15 + 11 k   obstacle slot k (k = 0 .. n_obstacles - 1), 11 entries:
  +0        1.0 if the slot holds an obstacle, else 0.0 (all entries of an empty slot are 0)
  +1        0.0 sphere, 1.0 box
  +2:+5     centre position in the base frame / ``POSITION_SCALE`` (10 m)
  +5:+8     centre velocity / ``VELOCITY_SCALE`` (1 m/s)
  +8:+11    half extents / ``POSITION_SCALE``; a sphere repeats its radius three times
==========  ===========================================================================

``achieved_goal`` is the tool position [m] and ``desired_goal`` the target tool position [m],
both in the base frame and not normalised. Every entry is clipped to the space's bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from redarm_gym.collision.primitives import Box, Sphere

POSITION_SCALE = 10.0  # [m]
VELOCITY_SCALE = 1.0  # [m/s]
OBS_BOUND = 5.0  # |normalised entry| <= OBS_BOUND
GOAL_BOUND = 15.0  # [m], |goal coordinate| <= GOAL_BOUND

JOINT_POS = slice(0, 6)
JOINT_VEL = slice(6, 12)
TOOL_POS = slice(12, 15)
N_ROBOT = 15
SLOT_SIZE = 11


@dataclass(frozen=True)
class ObstacleSlot:
    """A decoded obstacle slot: SI units, base frame."""

    present: bool
    is_box: bool
    position: np.ndarray  # (3,) [m]
    velocity: np.ndarray  # (3,) [m/s]
    half_extents: np.ndarray  # (3,) [m] (sphere: radius three times)


def observation_size(n_obstacles: int) -> int:
    """Length of the flat ``observation`` vector for ``n_obstacles`` slots."""
    return N_ROBOT + SLOT_SIZE * n_obstacles


def slot_slice(k: int) -> slice:
    """Slice of obstacle slot ``k`` in the ``observation`` vector."""
    start = N_ROBOT + SLOT_SIZE * k
    return slice(start, start + SLOT_SIZE)


def make_space(n_obstacles: int) -> spaces.Dict:
    """The goal-conditioned observation space with ``n_obstacles`` obstacle slots."""
    n = observation_size(n_obstacles)
    return spaces.Dict(
        {
            "observation": spaces.Box(-OBS_BOUND, OBS_BOUND, (n,), np.float32),
            "achieved_goal": spaces.Box(-GOAL_BOUND, GOAL_BOUND, (3,), np.float32),
            "desired_goal": spaces.Box(-GOAL_BOUND, GOAL_BOUND, (3,), np.float32),
        }
    )


class ObservationBuilder:
    """Builds observations for one arm and a fixed number of obstacle slots."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, max_velocity: np.ndarray,
                 n_obstacles: int) -> None:
        self.lower = np.asarray(lower, dtype=np.float64)
        self.half_range = 0.5 * (np.asarray(upper, dtype=np.float64) - self.lower)
        self.max_velocity = np.asarray(max_velocity, dtype=np.float64)
        self.n_obstacles = n_obstacles
        self._buffer = np.zeros(observation_size(n_obstacles))

    def set_obstacle_shapes(self, shapes: list[Sphere | Box]) -> None:
        """Write the constant part of the slots (presence, kind, size) for a new scenario."""
        if len(shapes) > self.n_obstacles:
            raise ValueError(f"{len(shapes)} obstacles do not fit {self.n_obstacles} slots")
        buf = self._buffer
        buf[N_ROBOT:] = 0.0
        for k, shape in enumerate(shapes):
            s = N_ROBOT + SLOT_SIZE * k
            buf[s] = 1.0
            if isinstance(shape, Box):
                buf[s + 1] = 1.0
                buf[s + 8:s + 11] = shape.half_extents / POSITION_SCALE
            else:
                buf[s + 8:s + 11] = shape.radius / POSITION_SCALE

    def build(self, q: np.ndarray, qd: np.ndarray, tool_position: np.ndarray,
              obstacle_positions: np.ndarray, obstacle_velocities: np.ndarray,
              goal_position: np.ndarray) -> dict[str, np.ndarray]:
        """The observation dict; obstacle arrays are (n_present, 3) [m], [m/s]."""
        buf = self._buffer
        buf[JOINT_POS] = (q - self.lower) / self.half_range - 1.0
        buf[JOINT_VEL] = qd / self.max_velocity
        buf[TOOL_POS] = tool_position / POSITION_SCALE
        n = len(obstacle_positions)
        if n:
            slots = buf[N_ROBOT:N_ROBOT + SLOT_SIZE * n].reshape(n, SLOT_SIZE)
            slots[:, 2:5] = obstacle_positions / POSITION_SCALE
            slots[:, 5:8] = obstacle_velocities / VELOCITY_SCALE
        obs = np.clip(buf, -OBS_BOUND, OBS_BOUND).astype(np.float32)
        return {
            "observation": obs,
            "achieved_goal": np.clip(tool_position, -GOAL_BOUND, GOAL_BOUND).astype(np.float32),
            "desired_goal": np.clip(goal_position, -GOAL_BOUND, GOAL_BOUND).astype(np.float32),
        }


def decode_robot(observation: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 max_velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q [rad|m], qd [rad/s|m/s], tool position [m]) from a flat ``observation`` (..., n)."""
    obs = np.asarray(observation, dtype=np.float64)
    lower = np.asarray(lower)
    q = lower + (obs[..., JOINT_POS] + 1.0) * 0.5 * (np.asarray(upper) - lower)
    qd = obs[..., JOINT_VEL] * np.asarray(max_velocity)
    return q, qd, obs[..., TOOL_POS] * POSITION_SCALE


def decode_obstacles(observation: np.ndarray) -> list[ObstacleSlot]:
    """The obstacle slots of one flat ``observation`` (n,), in SI units."""
    obs = np.asarray(observation, dtype=np.float64)
    if obs.ndim != 1 or (obs.shape[0] - N_ROBOT) % SLOT_SIZE:
        raise ValueError(f"not a flat Avoid-v0 observation: shape {obs.shape}")
    out = []
    for k in range((obs.shape[0] - N_ROBOT) // SLOT_SIZE):
        s = obs[slot_slice(k)]
        out.append(ObstacleSlot(
            present=bool(s[0] > 0.5), is_box=bool(s[1] > 0.5),
            position=s[2:5] * POSITION_SCALE, velocity=s[5:8] * VELOCITY_SCALE,
            half_extents=s[8:11] * POSITION_SCALE,
        ))
    return out
