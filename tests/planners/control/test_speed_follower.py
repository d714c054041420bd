"""The speed follower: its path parameterisation, its rollouts (the env's servo under its own
law) and its episodes, judged by PyBullet's contacts (``info["collision"]``)."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

import redarm_gym  # noqa: F401 - registers the env ids
from planners import PlannerParameterError, make_policy
from planners import make as make_planner
from planners.control import ControlSetup
from planners.control.config import FollowerConfig
from planners.control.path_track import PathTrack, track_rollouts
from planners.control.prediction import KnownMotion
from planners.control.safety import hold_then_brake
from planners.control.speed_follower import SpeedFollower
from planners.control.world import WorldState
from planners.evaluation import evaluate
from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.envs.servo import action_for_target, command_velocity


@pytest.fixture(scope="module")
def setup():
    return ControlSetup.from_env(gym.make("redarm_gym/Avoid-v1"))


def test_path_parameter_is_full_speed_time(setup):
    """sigma [s] is the full-speed time of each segment, so rate 1 keeps every joint at or
    below its velocity limit, and ``at`` interpolates the waypoints."""
    arm = setup.arm
    a = 0.5 * (arm.lower + arm.upper)
    b = a + np.array([0.2, 0.0, 0.1, 0.0, 0.0, 0.0])
    c = b + np.array([0.0, 0.05, 0.0, 0.0, 0.3, 0.0])
    track = PathTrack(np.stack([a, b, c]), arm.max_velocity)
    t_ab = max(0.2 / arm.max_velocity[0], 0.1 / arm.max_velocity[2])
    t_bc = max(0.05 / arm.max_velocity[1], 0.3 / arm.max_velocity[4])
    assert track.length == pytest.approx(t_ab + t_bc)
    np.testing.assert_allclose(track.at(0.0), a)
    corner = np.abs(track.at(t_ab) - b)  # the dense grid cuts a corner by at most a sample
    assert np.all(corner <= track.h * arm.max_velocity + 1e-12)
    np.testing.assert_allclose(track.at(t_ab / 2), (a + b) / 2, atol=1e-9)
    np.testing.assert_allclose(track.at(10.0), c)  # clamped at the end
    steps = np.abs(np.diff(track.grid, axis=0)) / track.h
    assert np.all(steps <= arm.max_velocity * (1 + 1e-9))


def test_rollout_first_period_is_the_action_the_follower_sends(setup):
    """Each rollout's first period is exactly the env's servo driven by the action built from
    that rollout's target; then the arm brakes to rest (exactly zero velocity)."""
    arm, rng = setup.arm, np.random.default_rng(3)
    q0 = 0.5 * (arm.lower + arm.upper)
    waypoints = q0 + np.cumsum(rng.uniform(-0.1, 0.1, (4, 6)), axis=0)
    track = PathTrack(np.vstack([q0, waypoints]), arm.max_velocity)
    qd0 = rng.uniform(-0.5, 0.5, 6) * arm.max_velocity
    rates = np.array([1.0, 0.5, 0.0, -0.5])
    n_sub, n_brake = setup.physics_substeps, 16
    qs, qds, sigmas, targets = track_rollouts(track, q0, qd0, 0.0, rates, 1, n_brake, arm,
                                              setup.control_dt, n_sub, 0.1, 1.0)
    assert qs.shape == (4, n_sub * (1 + n_brake), 6)
    for c in range(len(rates)):
        action = action_for_target(targets[c], q0, setup.control_dt, arm.max_velocity)
        v = command_velocity(action, q0, setup.velocity_mode, setup.control_dt, arm.lower,
                             arm.upper, arm.max_velocity)
        ref_q, ref_qd = hold_then_brake(setup, q0, qd0, v[None], 1, n_brake)
        np.testing.assert_allclose(qs[c], ref_q[0], atol=1e-12)
        np.testing.assert_allclose(qds[c], ref_qd[0], atol=1e-12)
        assert np.all(qds[c, -1] == 0.0)
    assert sigmas[0] > sigmas[1] > sigmas[2] == sigmas[3] == 0.0  # faster rates advance further


def test_an_arm_lagging_its_path_settles_at_the_end_without_overshoot(setup):
    """Tracking at full rate the last stretch of a path with the arm behind its path point
    and at full speed (the servo's lag after a fast stretch): every joint brakes for the end's
    value and comes to rest there, passing it by at most what one period's late braking
    allows (following the path point alone, the boom joint passed it by 0.08 rad here)."""
    arm = setup.arm
    goal = 0.5 * (arm.lower + arm.upper)
    direction = np.array([0.0, 0.0, 1.0, 0.5, 0.0, 0.0])
    start = goal - 0.4 * direction
    track = PathTrack(np.stack([start, goal]), arm.max_velocity)
    sigma = track.length - 0.5  # the path point 0.5 s of full speed before the end
    q = track.at(sigma - 0.06)  # the arm 0.06 s behind it
    qd = direction / np.max(direction / arm.max_velocity)  # moving at full speed
    n_go = 60
    qs, qds, _, _ = track_rollouts(track, q, qd, sigma, np.array([1.0]), n_go, 0, arm,
                                   setup.control_dt, setup.physics_substeps, 0.1,
                                   1.0)
    moving = direction != 0.0
    past = (qs[0][:, moving] - goal[moving]) * np.sign(direction[moving])
    assert past.max() <= 0.01  # [rad|m]
    np.testing.assert_allclose(qs[0, -1], goal, atol=1e-6)
    assert np.abs(qds[0, -1]).max() < 1e-6


def test_bad_follower_name_and_rates_are_clear_errors():
    env = gym.make("redarm_gym/Avoid-v1")
    with pytest.raises(PlannerParameterError, match="follower"):
        make_policy("hs", env, follower="teleport")
    with pytest.raises(PlannerParameterError, match="rates"):
        make_policy("hs", env, rates=(1.5,))


def test_observation_only_default_is_the_speed_follower():
    env = gym.make("redarm_gym/Avoid-v1")
    assert isinstance(make_policy("hs", env).followers[0], SpeedFollower)
    assert not isinstance(make_policy("hs", env, privileged=True).followers[0], SpeedFollower)


def test_reach_arrives_and_stops():
    """No obstacles: the follower arrives within tolerance and slower than success_speed."""
    env = gym.make("redarm_gym/Reach-v1")
    results = evaluate(env, make_policy("hs", env, max_iterations=200, plan_budget=60.0), 3,
                       seed=11)
    assert all(r.success for r in results)


def test_no_contact_on_tuning_seeds():
    """Observation-only, iteration budgets (deterministic), patrolling obstacles: no PyBullet
    contact, and most episodes arrive."""
    env = gym.make("redarm_gym/Avoid-v1")
    policy = make_policy("hs", env, max_iterations=200, plan_budget=60.0)
    results = evaluate(env, policy, 4, seed=0)
    assert not any(r.collision for r in results)
    assert sum(r.success for r in results) >= 3


def test_contacts_come_only_outside_the_guarantee():
    """Surprising obstacles, iteration budgets (deterministic), tuning seeds 0-5: most
    episodes arrive, and a PyBullet contact only ever follows, within a second, a step at
    which no action was predicted safe (every evasive candidate failed the check: outside the
    policy's guarantee), never accepted actions alone."""
    env = gym.make("redarm_gym/AvoidSurprise-v1")
    policy = make_policy("hs", env, max_iterations=200, plan_budget=60.0)
    stats = policy.stats[0]
    successes = 0
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        start, before = True, len(stats.unguarded_times)
        while True:
            action, _ = policy.predict(obs, episode_start=np.array([start]))
            start = False
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        successes += bool(info["is_success"])
        if info["collision"]:
            unguarded = stats.unguarded_times[before:]
            assert unguarded and unguarded[-1] >= env.unwrapped.sim_time - 1.0, seed
    assert successes >= 4


def test_guesses_on_the_start_or_goal_are_left_out_of_planning(setup):
    """Guessed obstacle positions that touch the arm (inflated by the planning margin) at the
    start or the goal are dropped, the others kept; the checker agrees that the dropped ones
    collide with the inflated arm there."""
    follower = SpeedFollower(make_planner("hs"), setup)
    arm = setup.arm
    start = 0.5 * (arm.lower + arm.upper)
    goal = start + 0.2 * (arm.upper - arm.lower)
    tool = {name: arm.fk(q)[:3, 3] for name, q in (("start", start), ("goal", goal))}
    shapes = (Sphere(center=tool["start"], radius=0.3), Box(center=tool["goal"],
              half_extents=np.full(3, 0.2)), Sphere(center=tool["start"] + 40.0, radius=0.3))
    kept = follower._apart_from(shapes, np.stack([start, goal]))
    assert kept == (shapes[2],)
    inflated = CollisionChecker(arm, margin=follower.config.replanning.safety_margin)
    assert inflated.in_collision(start, [shapes[0]]) and inflated.in_collision(goal, [shapes[1]])
    assert follower._apart_from((), np.stack([start, goal])) == ()



def _waits_after(follower: SpeedFollower, setup, outcomes: list[bool]) -> list[int]:
    """Control periods until the next replan after each replan outcome (True: a path found)."""
    arm, dt = setup.arm, setup.control_dt
    q = 0.5 * (arm.lower + arm.upper)
    goal = q + 0.1 * (arm.upper - arm.lower)
    state = WorldState(0.0, q, np.zeros(6), goal, KnownMotion(()))
    waits = []
    for k, found in enumerate(outcomes):
        t = 10.0 * k
        follower._adopt(replace(state, time=t), q, np.stack([q, goal]) if found else None, False)
        waits.append(round((follower.next_replan_time - t) / dt))
    return waits


def test_failed_replans_back_off_up_to_retry_backoff(setup):
    """Each consecutive failed replan doubles the wait before the next one, up to
    ``retry_backoff`` times ``retry_steps``; a found path resets it; 1 keeps it constant."""
    follower = SpeedFollower(make_planner("hs"), setup,
                             FollowerConfig.from_options(retry_steps=2, retry_backoff=8))
    outcomes = [False] * 6 + [True, False, False]
    assert _waits_after(follower, setup, outcomes) == [2, 4, 8, 16, 16, 16, 2, 2, 4]
    flat = SpeedFollower(make_planner("hs"), setup,
                         FollowerConfig.from_options(retry_steps=2, retry_backoff=1))
    assert _waits_after(flat, setup, outcomes) == [2] * len(outcomes)
    with pytest.raises(PlannerParameterError, match="retry_backoff"):
        FollowerConfig.from_options(retry_backoff=0)
