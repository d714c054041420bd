"""redarm-gym: the redundant boom manipulator of the seed paper among moving obstacles.

``import redarm_gym`` registers the env ids in ``ENV_IDS`` with Gymnasium; the env module
itself (and PyBullet) is imported only when an env is made.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

MAX_EPISODE_STEPS = 300  # 15 s at the default 20 Hz

V1_TIERS: dict[str, str] = {
    "redarm_gym/Avoid-v1": "avoid",
    "redarm_gym/AvoidSurprise-v1": "surprise",
    "redarm_gym/AvoidCrowded-v1": "crowded",
    "redarm_gym/AvoidAdversarial-v1": "adversarial",
    "redarm_gym/Reach-v1": "reach",
}
"""The v1 ids and their tiers (``redarm_gym.envs.tiers.TIERS``): arrive-and-stop success."""

ENV_IDS: list[str] = ["redarm_gym/Avoid-v0", "redarm_gym/Reach-v0", *V1_TIERS]

DEFAULT_ENV_ID = "redarm_gym/Avoid-v1"  # what the CLI, the benchmarks and training use by default

_KWARGS: dict[str, dict[str, object]] = {
    "redarm_gym/Avoid-v0": {},
    "redarm_gym/Reach-v0": {"n_obstacles": 0, "near_goal": True},
    **{env_id: {"tier": name} for env_id, name in V1_TIERS.items()},
}

for _env_id in ENV_IDS:
    if _env_id not in registry:
        register(id=_env_id, entry_point="redarm_gym.envs.avoid:AvoidEnv",
                 max_episode_steps=MAX_EPISODE_STEPS, kwargs=dict(_KWARGS[_env_id]))
