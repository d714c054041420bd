"""Helpers of the control tests."""

from __future__ import annotations

import pytest


def _contact_free_episode(env, policy, seed: int) -> dict:
    """Run one episode of ``policy`` from ``env.reset(seed=seed)``, asserting at every step
    that PyBullet reports no contact; the last step's info."""
    obs, _ = env.reset(seed=seed)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
        assert not info["collision"]
        done = terminated or truncated
    return info


@pytest.fixture(scope="session")
def contact_free_episode():
    return _contact_free_episode
