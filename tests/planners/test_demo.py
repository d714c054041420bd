"""``redarm demo`` runs on the default scenario, succeeds, and writes its files."""

from __future__ import annotations

import json

import imageio.v2 as imageio

from planners.cli import main


def test_demo_default_seed_succeeds_and_writes_files(tmp_path, capsys) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "--privileged", "--out", str(out), "--frame-every", "8"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["collision"] is False
    assert summary["min_clearance_m"] > 0
    assert summary["final_tool_error_m"] < 0.05
    ratios = summary["first_plan_limit_ratios"]
    for name in ("velocity_ratio", "acceleration_ratio", "jerk_ratio", "fd_acceleration_ratio"):
        assert max(ratios[name]) <= 1.0 + 1e-6, name
    frames = imageio.mimread(out / "demo.gif")
    assert len(frames) >= 5 and frames[0].shape[2] in (3, 4)
    assert frames[0].std() > 5  # a rendered scene, not a blank image
    video = imageio.get_reader(out / "demo.mp4")
    assert video.count_frames() == len(frames)
    assert video.get_data(0).shape[:2] == frames[0].shape[:2]
    assert (out / "clearance.png").stat().st_size > 10_000
    assert (out / "trajectory.png").stat().st_size > 10_000
    assert (out / "trajectory.csv").read_text().count("\n") > 100
    assert "reached the target" in capsys.readouterr().out


def test_demo_rejects_unknown_planner(tmp_path, capsys) -> None:
    assert main(["demo", "--planner", "nope", "--out", str(tmp_path)]) == 2
    assert "hs" in capsys.readouterr().out  # the error lists the valid names


def test_demo_into_an_unwritable_place_is_a_one_line_error(tmp_path, capsys) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert main(["demo", "--out", str(blocker / "sub")]) == 2
    out = capsys.readouterr().out.strip()
    assert out.startswith("redarm demo: error: cannot write to") and "\n" not in out


def test_frames_show_the_tool_path_and_target() -> None:
    """The recorder's overlay changes the frame where the path and the target are drawn."""
    import gymnasium as gym
    import numpy as np

    import redarm_gym
    from planners.cli.recording import PATH_COLOR, EpisodeRecorder

    env = gym.make(redarm_gym.DEFAULT_ENV_ID, render_mode="rgb_array")
    env.reset(seed=3)
    rec = EpisodeRecorder(frame_every=1)
    rec(env, {})
    for _ in range(10):
        env.step(np.ones(6, dtype=np.float32))
        rec(env, {})
    u = env.unwrapped
    plain = env.render()
    drawn = rec.frames[-1]
    env.close()
    assert len(rec.frames) == 11 and rec.clearance_table().shape == (11, len(u.obstacles))
    changed = np.any(drawn != plain, axis=2)
    assert changed.sum() > 50
    path_px = u.project_to_frame(np.asarray(rec.tool_path))
    c, r = np.rint(path_px[-1]).astype(int)
    assert tuple(drawn[r, c]) == PATH_COLOR


def test_the_drawn_beliefs_contain_the_obstacles() -> None:
    """``policy.beliefs(h)``: balls that hold each obstacle's centre over the next h seconds."""
    import gymnasium as gym
    import numpy as np

    import planners

    env = gym.make("redarm_gym/AvoidSurprise-v1")
    obs, _ = env.reset(seed=5)
    u = env.unwrapped
    policy = planners.make_policy("hs", env, plan_budget=1e6, max_iterations=5)
    assert planners.make_policy("hs", env, privileged=True).beliefs(1.0) == []
    for _ in range(3):
        action, _ = policy.predict(obs)
        now = u.sim_time
        balls = policy.beliefs(1.0)
        assert len(balls) == len(u.obstacles)
        for (center, radius), ob in zip(balls, u.obstacles, strict=True):
            true = ob.position_at(now + np.linspace(0.0, 1.0, 21))
            assert np.linalg.norm(true - center, axis=1).max() <= radius
        obs, *_ = env.step(action)
    env.close()
