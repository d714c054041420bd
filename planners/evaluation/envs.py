"""Making an env by id for evaluation and training (``gym.make`` with the ids registered)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

import redarm_gym


class EnvMakeError(ValueError):
    """An env id or keyword arguments that ``gym.make`` refuses."""


def make_env(env_id: str = redarm_gym.DEFAULT_ENV_ID, env_kwargs: dict[str, Any] | None = None
             ) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)``; raises :class:`EnvMakeError` with the reason."""
    try:
        return gym.make(env_id, **(env_kwargs or {}))
    except (gym.error.Error, TypeError) as err:
        raise EnvMakeError(f"cannot make env {env_id!r} with kwargs {env_kwargs}: {err}") from err
