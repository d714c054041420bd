"""Speed and scenario statistics of ``redarm_gym/Avoid-v0``; prints one JSON document.

Default run (speed; wall-clock rates, plus CPU-time rates of this process, which are less
sensitive to a shared machine): env steps/s at the default settings without rendering (random
actions, ``gym.make`` wrappers included, auto-reset on episode end), the median ``reset`` time, the
steps/s of SB3's ``SubprocVecEnv`` with 2 processes, and, as a peer measured in the same run,
the control steps/s the same arm would give stepped by PyBullet's dynamics with position
motors at 240 Hz (12 ``stepSimulation`` per 50 ms control step).

``--naive N``: share of seeds 0..N-1 whose straight joint-space motion start -> IK goal at
full speed collides, executed in the env (``StraightLinePolicy``, PyBullet ground truth), and
the same share from the exact ``CollisionChecker`` on the ideal timed motion.

``--solvable N``: for seeds 0..N-1, OMPL RRTConnect (``planners``) on the obstacles' swept
volumes (``redarm_gym.envs.solvability``) with a 0.05 m margin; each path found is executed in
the env by ``PathFollowerPolicy`` (in a ``--episode`` long episode: the follower stops at every
waypoint); reports the share found, the share executed with success and the failures.

    .venv/bin/python benchmarks/bench_env.py [--steps 20000] [--naive 500] [--solvable 50]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import gymnasium as gym
import numpy as np

import redarm_gym
from planners.control import PathFollowerPolicy, StraightLinePolicy
from planners.evaluation import run_episode

ENV_ID = redarm_gym.DEFAULT_ENV_ID


def steps_per_second(n_steps: int, seed: int) -> dict:
    env = gym.make(ENV_ID)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    episodes = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
            episodes += 1
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return {"steps": n_steps, "episodes_ended": episodes, "wall_s": wall, "cpu_s": cpu,
            "steps_per_s": n_steps / wall, "steps_per_cpu_s": n_steps / cpu}


def reset_times(n_resets: int, seed: int) -> dict:
    env = gym.make(ENV_ID)
    env.reset(seed=seed)  # compile / warm up
    times, cpu = [], []
    for s in range(seed, seed + n_resets):
        t0, c0 = time.perf_counter(), time.process_time()
        env.reset(seed=s)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    env.close()
    ms = np.array(times) * 1e3
    return {"resets": n_resets, "median_ms": float(np.median(ms)),
            "p90_ms": float(np.percentile(ms, 90)), "max_ms": float(ms.max()),
            "median_cpu_ms": float(np.median(cpu) * 1e3)}


def subproc_steps_per_second(n_steps: int, n_envs: int, seed: int) -> dict:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(ENV_ID, n_envs=n_envs, seed=seed, vec_env_cls=SubprocVecEnv)
    venv.reset()
    rng = np.random.default_rng(seed)
    n_calls = n_steps // n_envs
    actions = rng.uniform(-1, 1, (n_calls, n_envs, 6)).astype(np.float32)
    t0 = time.perf_counter()
    for a in actions:
        venv.step(a)
    wall = time.perf_counter() - t0
    venv.close()
    return {"n_envs": n_envs, "env_steps": n_calls * n_envs, "wall_s": wall,
            "steps_per_s": n_calls * n_envs / wall}


def pybullet_dynamics_peer(n_steps: int, seed: int) -> dict:
    """Control steps/s of the same URDF under PyBullet dynamics + position motors at 240 Hz."""
    import pybullet as pb

    from redarm_gym.robot import RedArm

    arm = RedArm()
    cid = pb.connect(pb.DIRECT)
    robot = pb.loadURDF(str(arm.pybullet_urdf_path()), useFixedBase=True,
                        flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_SELF_COLLISION,
                        physicsClientId=cid)
    pb.setGravity(0, 0, -9.81, physicsClientId=cid)
    pb.setTimeStep(1.0 / 240.0, physicsClientId=cid)
    joints = list(range(6))
    for j, q in enumerate(arm.q_home):
        pb.resetJointState(robot, j, float(q), physicsClientId=cid)
    rng = np.random.default_rng(seed)
    targets = rng.uniform(arm.lower, arm.upper, (n_steps, 6))
    t0 = time.perf_counter()
    for target in targets:
        pb.setJointMotorControlArray(robot, joints, pb.POSITION_CONTROL,
                                     targetPositions=target.tolist(),
                                     forces=arm.max_effort.tolist(), physicsClientId=cid)
        for _ in range(12):
            pb.stepSimulation(physicsClientId=cid)
        pb.getContactPoints(bodyA=robot, physicsClientId=cid)
    wall = time.perf_counter() - t0
    pb.disconnect(physicsClientId=cid)
    return {"control_steps": n_steps, "wall_s": wall, "steps_per_s": n_steps / wall}


def _contact_kinds(env: gym.Env, info: dict) -> None:
    """Observer of the episode loop: remembers the contacts of the step that collided."""
    if info.get("collision"):
        env.unwrapped.hit_kinds = sorted({c.kind for c in env.unwrapped.last_contacts})


def naive_rate(n_seeds: int) -> dict:
    env = gym.make(ENV_ID)
    u = env.unwrapped
    policy = StraightLinePolicy(env)
    env_hits, checker_hits, kinds, durations = 0, 0, {}, []
    for s in range(n_seeds):
        u.hit_kinds = []
        result = run_episode(env, policy, s, observe=_contact_kinds)
        motion = u.scenario.naive_motion
        durations.append(motion.duration)
        t = np.arange(0.0, motion.duration + 1e-9, 0.01)
        checker_hits += bool(u.checker.in_collision(motion.position(t), u.obstacles,
                                                    times=t).any())
        if result.collision:
            env_hits += 1
            for kind in u.hit_kinds:
                kinds[kind] = kinds.get(kind, 0) + 1
    env.close()
    return {"seeds": [0, n_seeds - 1], "env_collision_rate": env_hits / n_seeds,
            "checker_collision_rate_ideal_timing": checker_hits / n_seeds,
            "contact_kinds": kinds, "naive_duration_s_median": float(np.median(durations))}


def solvable_share(n_seeds: int, budget: float, episode_s: float) -> dict:
    import planners
    from redarm_gym.collision import CollisionChecker
    from redarm_gym.envs.solvability import swept_shapes

    env = gym.make(ENV_ID)
    u = env.unwrapped
    env = gym.wrappers.TimeLimit(u, max_episode_steps=round(episode_s / u.control_dt))
    checker = CollisionChecker(u.arm, margin=0.05)
    planner = planners.make("ompl-rrtconnect")
    found = executed = 0
    plan_times, failures = [], []
    for s in range(n_seeds):
        env.reset(seed=s)
        shapes = swept_shapes(u.obstacles, horizon=episode_s)
        problem = planners.Problem.create(checker, u.q, u.q_goal, obstacles=shapes)
        result = planner.plan(problem, time_budget=budget, seed=s)
        if not result.success:
            continue
        found += 1
        plan_times.append(result.planning_time)
        policy = PathFollowerPolicy(env, result.waypoints)
        u.hit_kinds = []
        episode = run_episode(env, policy, s, observe=_contact_kinds)  # same seed, same scene
        executed += episode.success
        if not episode.success:
            failures.append({"seed": s, "collision": episode.collision,
                             "contacts": u.hit_kinds, "sim_time_s": episode.sim_time,
                             "path_duration_s": policy.motion.duration,
                             "ee_error_m": episode.final_ee_error})
    env.close()
    return {"seeds": [0, n_seeds - 1], "budget_s": budget, "episode_s": episode_s,
            "found_share": found / n_seeds,
            "executed_success_share": executed / n_seeds,
            "planning_time_s_median": float(np.median(plan_times)) if plan_times else None,
            "execution_failures": failures}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="env steps to time")
    parser.add_argument("--resets", type=int, default=300, help="resets to time")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--naive", type=int, default=0, help="seeds for the naive rate")
    parser.add_argument("--solvable", type=int, default=0, help="seeds for the OMPL check")
    parser.add_argument("--budget", type=float, default=2.0, help="OMPL budget per seed [s]")
    parser.add_argument("--episode", type=float, default=30.0,
                        help="episode length [s] for executing the OMPL paths (the follower "
                             "stops at every waypoint; the env's default is 15 s)")
    parser.add_argument("--skip-speed", action="store_true")
    args = parser.parse_args()
    out: dict = {"env_id": ENV_ID, "seed": args.seed, "python": platform.python_version(),
                 "cpu_count": os.cpu_count(), "load_avg_start": os.getloadavg()}
    if not args.skip_speed:
        single = steps_per_second(args.steps, args.seed)
        peer = pybullet_dynamics_peer(max(args.steps // 10, 200), args.seed)
        out["single_process"] = single
        out["reset"] = reset_times(args.resets, args.seed)
        out["subproc_vec_env_2"] = subproc_steps_per_second(args.steps, 2, args.seed)
        out["peer_pybullet_dynamics_240hz"] = peer
        out["ratio_single_vs_peer"] = single["steps_per_s"] / peer["steps_per_s"]
    if args.naive:
        out["naive"] = naive_rate(args.naive)
    if args.solvable:
        out["solvable"] = solvable_share(args.solvable, args.budget, args.episode)
    out["load_avg_end"] = os.getloadavg()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
