"""The v0 ids stay as they were: seeded episodes replay the observations recorded before v1."""

import numpy as np
import pytest
from v0_reference import EPISODES, REFERENCE, key, rollout


@pytest.mark.parametrize(("env_id", "seed"), EPISODES)
def test_v0_episode_replays_the_recorded_observations(env_id, seed):
    recorded = np.load(REFERENCE)
    now = rollout(env_id, seed)
    for field, value in now.items():
        np.testing.assert_array_equal(value, recorded[key(env_id, seed, field)], err_msg=field)
