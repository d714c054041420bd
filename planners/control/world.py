"""What a controller knows of its env: read once (``ControlSetup``) and per step (``WorldState``).

``ControlSetup.from_env`` reads the arm model, the control period, the servo substeps and the
action mode from the env once; ``privileged_state`` reads the live state of the env each step,
obstacle motion models included (the oracle: their true future). The observation-only state
is ``planners.control.observer.Observer``'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planners.control.prediction import KnownMotion, ReachableSets
from redarm_gym.collision import CollisionChecker
from redarm_gym.envs import ControlMode
from redarm_gym.robot import RedArm


@dataclass(frozen=True, eq=False)
class ControlSetup:
    """The env's fixed facts a controller relies on.

    ``control_dt`` [s] is the control period, split into ``physics_substeps`` servo substeps;
    ``velocity_mode`` says how an action is read (``redarm_gym.envs.servo.command_velocity``);
    ``checker`` is an exact (margin 0) checker of ``arm``.
    """

    arm: RedArm
    control_dt: float
    physics_substeps: int
    velocity_mode: bool
    checker: CollisionChecker

    @classmethod
    def from_env(cls, env: Any) -> ControlSetup:
        """The setup of a gymnasium ``AvoidEnv`` (wrapped or not)."""
        u = env.unwrapped
        return cls(u.arm, float(u.control_dt), int(u.physics_substeps),
                   u.control_mode is ControlMode.VELOCITY, CollisionChecker(u.arm))


Obstacles = KnownMotion | ReachableSets  # the obstacles' future, as known or as predicted


@dataclass(frozen=True, eq=False)
class WorldState:
    """One control instant: ``time`` [s], joint positions ``q`` [rad|m] and velocities ``qd``
    (6,), the goal configuration ``q_goal`` (6,) and the obstacles' future (``prediction``)."""

    time: float
    q: np.ndarray
    qd: np.ndarray
    q_goal: np.ndarray
    obstacles: Obstacles


def privileged_state(env: Any) -> WorldState:
    """The live state of ``env`` (its unwrapped env), the obstacles' motion models included."""
    u = env.unwrapped
    return WorldState(float(u.sim_time), np.array(u.q, dtype=np.float64),
                      np.array(u.qd, dtype=np.float64), np.array(u.q_goal, dtype=np.float64),
                      KnownMotion(u.obstacles))
