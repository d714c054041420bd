"""Where the observation-only policy's contacts come from: per episode (JSON on stdout), the step
of the PyBullet contact, the last step whose action was an accepted path action, and the steps
at which the safety filter's fallback acted with no candidate predicted safe (outside the
policy's guarantee).

With ``--truth``, also the point of no return, judged against the obstacles' true future
(read from the env, for this measurement only; the policy never sees it): after every step,
each of the safety filter's evasive candidates (``SafetyFilter.evasive_candidates``, drawn from
a generator of the script's own, so the policy's draws are untouched) is rolled out held for
``escape_steps`` periods and then braking, and checked against the true obstacles at every
substep. ``last_true_escape_step`` is the last step after which one of them truly stays clear;
``regime_at_last_escape`` says what the policy did at that step: ``path`` (a path action,
predicted safe), ``fallback`` (an evasive action predicted safe) or ``unguarded`` (an evasive
action with none predicted safe). A contact whose last escape passed while the actions were
predicted safe is one that the one-period-and-braking guarantee (passive safety) let happen.

    python benchmarks/contact_causes.py --env redarm_gym/AvoidSurprise-v1 --seeds 1000020,1000039
    python benchmarks/contact_causes.py --env redarm_gym/AvoidAdversarial-v1 --truth \
        --seeds 1000000-1000099 --options '{"max_iterations": 200, "plan_budget": 60.0}'

The episodes run paused (the world waits for each step), as ``redarm eval`` without
``--realtime``; the planner's wall-clock budget can make a rerun differ from an earlier one
(``--options`` with an iteration budget makes it deterministic).
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np

import redarm_gym  # noqa: F401 - registers the env ids
from planners import make_policy
from planners.control.safety import rollout_clearances
from planners.control.world import privileged_state

REGIMES = ("path", "fallback", "unguarded")


def true_escape(env: gym.Env, policy, step: int) -> float:
    """The largest worst clearance [m] against the true obstacles that any evasive candidate
    of the policy's safety filter keeps from the env's state now (held ``escape_steps``
    periods, then braking), the candidates drawn from a generator seeded by ``step``."""
    follower = policy.followers[0]
    safety = follower.safety
    truth = privileged_state(env)
    candidates = safety.evasive_candidates(truth, np.zeros(6), np.random.default_rng(step))
    qs, qds = safety.rollout(truth, candidates, safety.config.escape_steps)
    return float(rollout_clearances(follower.setup, truth, qs, qds, False).min(axis=1).max())


def episode(env: gym.Env, policy, seed: int, truth: bool = False) -> dict:
    """One episode's record (see the module docstring), read from the follower's
    ``StepStats`` (``n_safety_overrides``: the fallback acted; ``unguarded_times``: with no
    candidate predicted safe)."""
    stats = policy.followers[0].stats
    regimes: list[int] = []  # index into REGIMES, per step
    escapes: list[float] = []
    obs, _ = env.reset(seed=seed)
    start, info = True, {}
    while True:
        overrides, unguarded = stats.n_safety_overrides, len(stats.unguarded_times)
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        regimes.append(2 if len(stats.unguarded_times) > unguarded
                       else int(stats.n_safety_overrides > overrides))
        start = False
        obs, _, term, trunc, info = env.step(action)
        if truth:
            escapes.append(true_escape(env, policy, len(regimes)))
        if term or trunc:
            break
    unsafe = [i for i, r in enumerate(regimes) if r == 2]
    n = len(regimes)
    record = {"seed": seed, "collision": bool(info["collision"]),
              "success": bool(info["is_success"]), "steps": n,
              "last_path_step": max((i for i, r in enumerate(regimes) if r == 0), default=None),
              "unsafe_fallback_steps": len(unsafe),
              "unsafe_fallback_in_last_20": sum(i >= n - 20 for i in unsafe)}
    if truth and record["collision"]:
        last = max((i for i, e in enumerate(escapes) if e >= 0.0), default=None)
        streak = n
        while streak > 0 and regimes[streak - 1] == 2:
            streak -= 1
        record.update({
            "last_true_escape_step": last,
            "regime_at_last_escape": None if last is None else REGIMES[regimes[last]],
            "final_unguarded_streak_from": streak if streak < n else None})
    return record


def parse_seeds(text: str) -> list[int]:
    """``"1,5,7"`` or ``"1000000-1000099"`` (inclusive) as a list of seeds."""
    if "-" in text and "," not in text:
        first, last = (int(s) for s in text.split("-"))
        return list(range(first, last + 1))
    return [int(s) for s in text.split(",")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="redarm_gym/AvoidSurprise-v1")
    parser.add_argument("--seeds", required=True,
                        help="comma-separated env seeds, or an inclusive range FIRST-LAST")
    parser.add_argument("--planner", default="hs")
    parser.add_argument("--options", default="{}", help="make_policy keywords (JSON)")
    parser.add_argument("--truth", action="store_true",
                        help="also the point of no return against the true future (module doc)")
    args = parser.parse_args()
    env = gym.make(args.env)
    policy = make_policy(args.planner, env, **json.loads(args.options))
    records = [episode(env, policy, s, args.truth) for s in parse_seeds(args.seeds)]
    report: dict = {"env": args.env, "planner": args.planner, "options": args.options,
                    "episodes": records}
    if args.truth:
        contacts = [r for r in records if r["collision"]]
        report["contacts"] = len(contacts)
        report["last_escape_regimes"] = {
            k: sum(r["regime_at_last_escape"] == k for r in contacts) for k in REGIMES}
        report["last_escape_regimes"]["never"] = sum(
            r["regime_at_last_escape"] is None for r in contacts)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
