"""Control: following plans in an env, predicting obstacles, the safety filter, the policies.

``make_policy(name, env, **options)`` is a planner as an SB3-style policy (``policy``); it runs
one ``PlanFollower`` (``follower``, built from ``replanning``, ``evasion`` and ``timed_plan``)
per env, guarded by the ``SafetyFilter`` (``safety``), on a ``WorldState`` (``world``): read
from the observation by an ``Observer`` (``observer``; the obstacles as reachable sets,
``prediction``) or, with ``privileged=True``, from the live env. Its options are documented
once, in ``config``. ``StraightLinePolicy`` and ``PathFollowerPolicy`` (``straight_line``)
execute fixed reference motions.
"""

from planners.control.config import (
    EvasionConfig,
    FollowerConfig,
    PredictionConfig,
    ReplanningConfig,
    SafetyConfig,
)
from planners.control.follower import PlanFollower, StepStats
from planners.control.observer import Observer
from planners.control.policy import ScriptedPolicy, make_policy
from planners.control.prediction import KnownMotion, ObstacleBounds, ReachableSets
from planners.control.safety import SafetyFilter
from planners.control.straight_line import (
    PathFollowerPolicy,
    PiecewiseLinearMotion,
    StraightLinePolicy,
)
from planners.control.world import ControlSetup, WorldState, privileged_state

__all__ = [
    "ControlSetup",
    "EvasionConfig",
    "FollowerConfig",
    "KnownMotion",
    "Observer",
    "ObstacleBounds",
    "PathFollowerPolicy",
    "PiecewiseLinearMotion",
    "PlanFollower",
    "PredictionConfig",
    "ReachableSets",
    "ReplanningConfig",
    "SafetyConfig",
    "SafetyFilter",
    "ScriptedPolicy",
    "StepStats",
    "StraightLinePolicy",
    "WorldState",
    "make_policy",
    "privileged_state",
]
