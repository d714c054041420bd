"""DAgger with the observation-only expert under an iteration budget: labels that depend on the
observations alone, from one expert per episode that sees every observation the student sees.

Short Avoid-v1 episodes (moving obstacles), one process; the expert's planning calls are bounded
by iterations, with a wall-clock budget they never reach, so every label asserted is
deterministic.
"""

from __future__ import annotations

import numpy as np

from planners.evaluation import make_env
from planners.rl.demonstrations import Demonstrations, collect, make_expert

AVOID = "redarm_gym/Avoid-v1"
ENV_KWARGS = {"max_episode_steps": 30}
ITERATIONS = {"max_iterations": 20, "plan_budget": 60.0}
SEEDS = [9_003, 9_004]


class _Drift:
    """A student that always turns the base joint one way (it leaves the expert's path)."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action = np.zeros(6, dtype=np.float32)
        action[0] = 0.5
        return action, state


def _mixed(rng_seed: int = 0) -> Demonstrations:
    return collect(AVOID, ENV_KWARGS, SEEDS, student=_Drift(), beta=0.5, rng_seed=rng_seed,
                   privileged=False, expert_options=ITERATIONS)


def _episode_starts(demos: Demonstrations) -> np.ndarray:
    starts = np.zeros(len(demos), dtype=bool)
    starts[np.cumsum([0] + [int(e["steps"]) for e in demos.episodes[:-1]])] = True
    return starts


def test_iteration_budgeted_observation_only_labels_repeat_bit_for_bit() -> None:
    a, b = _mixed(), _mixed()
    assert len(a) == len(b) == sum(int(e["steps"]) for e in a.episodes)
    np.testing.assert_array_equal(a.actions, b.actions)
    for key, value in a.observations.items():
        np.testing.assert_array_equal(value, b.observations[key])
    # the mixture really drove with both: another mixing seed visits other states
    c = _mixed(rng_seed=1)
    n = min(len(a), len(c))
    assert not np.array_equal(a.observations["observation"][:n], c.observations["observation"][:n])


def test_the_labels_are_one_experts_answers_to_every_observation_in_order() -> None:
    """Replaying the recorded observations through one fresh expert (reset only at each
    episode's start) gives the recorded labels: the labeller keeps its plan through the
    episode and sees each state the student drove to, nothing else."""
    demos = _mixed()
    starts = _episode_starts(demos)
    env = make_env(AVOID, ENV_KWARGS)
    kept = make_expert(env, seed=0, privileged=False, options=ITERATIONS)
    rows = [{k: v[i] for k, v in demos.observations.items()} for i in range(len(demos))]
    replayed = np.stack([kept.predict(r, episode_start=np.array([s]))[0]
                         for r, s in zip(rows, starts, strict=True)])
    np.testing.assert_array_equal(replayed, demos.actions)
    # a fresh expert per state (each observation an episode start) labels otherwise: what
    # the kept expert carries over from step to step changes its answers
    fresh = make_expert(env, seed=0, privileged=False, options=ITERATIONS)
    memoryless = np.stack([fresh.predict(r, episode_start=np.array([True]))[0] for r in rows])
    env.close()
    np.testing.assert_array_equal(memoryless[starts], demos.actions[starts])
    assert not np.allclose(memoryless, demos.actions, atol=1e-3)


def test_a_memoryless_expert_labels_each_observation_alone() -> None:
    """``memoryless=True`` resets the expert before every label: the recorded labels are a
    function of the observation alone, so a fresh expert asked about the recorded states in
    another order (reversed) gives them back, and they differ from the kept expert's."""
    demos = collect(AVOID, ENV_KWARGS, SEEDS, student=_Drift(), beta=0.5, rng_seed=0,
                    privileged=False, expert_options=ITERATIONS, memoryless=True)
    env = make_env(AVOID, ENV_KWARGS)
    fresh = make_expert(env, seed=0, privileged=False, options=ITERATIONS)
    order = np.arange(len(demos))[::-1]
    relabelled = np.stack([
        fresh.predict({k: v[i] for k, v in demos.observations.items()},
                      episode_start=np.array([True]))[0] for i in order])
    env.close()
    np.testing.assert_array_equal(relabelled, demos.actions[order])
    kept = _mixed()
    n = min(len(kept), len(demos))
    assert not np.allclose(kept.actions[:n], demos.actions[:n], atol=1e-3)
