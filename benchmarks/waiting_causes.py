"""How much of the observation-only policy's waiting its worst-case prediction costs: of the steps
at which no path rate is predicted safe against the reachable sets (so the arm waits or evades),
the share at which full speed along the path, or any rate, would have kept ``min_clearance``
against the obstacles' true future (read from the env for this measurement only; the policy
never sees it). JSON on stdout.

    python benchmarks/waiting_causes.py --env redarm_gym/AvoidCrowded-v1 --seed 100 --episodes 20 \
        --options '{"max_iterations": 200, "plan_budget": 60.0}'

The episodes run paused, as ``redarm eval`` without ``--realtime``; with iteration budgets
(``--options`` above) they are deterministic.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections import Counter

import gymnasium as gym

import redarm_gym  # noqa: F401 - registers the env ids
from planners import make_policy
from planners.control.path_track import track_rollouts
from planners.control.safety import rollout_clearance
from planners.control.world import privileged_state
from planners.evaluation import run_episode


def watch(env: gym.Env, follower, tally: Counter) -> None:
    """Count, on ``follower`` (a ``SpeedFollower``), the steps with no rate predicted safe and
    which of them the true future would have allowed at full speed and at any rate."""
    choose = follower._path_action

    def path_action(state):
        sigma = follower.sigma
        action = choose(state)
        if action is not None:
            tally["rate_predicted_safe"] += 1
            return action
        s, sp = follower.setup, follower.config.path_speed
        true = dataclasses.replace(state, obstacles=privileged_state(env).obstacles)
        qs, qds, _, _ = track_rollouts(follower.track, state.q, state.qd, sigma, follower.rates,
                                       1, follower.n_brake, s.arm, s.control_dt,
                                       s.physics_substeps, sp.lead_max, follower.stop_rate)
        worst = rollout_clearance(s, true, qs, qds, True, follower._until_rested(qds))
        safe = worst >= follower.config.safety.min_clearance
        tally["no_rate_predicted_safe"] += 1
        tally["of_which_full_speed_truly_safe"] += bool(safe[0])
        tally["of_which_some_rate_truly_safe"] += bool(safe.any())
        return None

    follower._path_action = path_action


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="redarm_gym/AvoidCrowded-v1")
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--options", default="{}", help="make_policy options, JSON")
    args = parser.parse_args()
    env = gym.make(args.env)
    policy = make_policy("hs", env, **json.loads(args.options))
    tally: Counter = Counter()
    watch(env, policy.followers[0], tally)
    outcomes: Counter = Counter()
    for seed in range(args.seed, args.seed + args.episodes):
        result = run_episode(env, policy, seed)
        outcomes["success" if result.success else
                 "collision" if result.collision else "timeout"] += 1
    waits = max(tally["no_rate_predicted_safe"], 1)
    print(json.dumps({"env": args.env, "seeds": [args.seed, args.seed + args.episodes - 1],
                      "options": json.loads(args.options), "outcomes": dict(outcomes),
                      "steps": dict(tally),
                      "share_full_speed_truly_safe":
                          tally["of_which_full_speed_truly_safe"] / waits}, indent=1))


if __name__ == "__main__":
    main()
