"""Recording one demo episode: annotated frames, the tool's path and per-obstacle clearances.

``EpisodeRecorder`` is an observer of :func:`planners.evaluation.run_episode`: after every env
step it stores the time, the tool position and the arm's clearance to each obstacle (PyBullet),
and every ``frame_every`` steps a rendered frame with the tool's path so far (yellow), the
target (green ring) and, when a ``beliefs`` callable is given, what the policy believes about
each obstacle (its predicted reachable set, a translucent blue disc with a blue outline).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from planners.cli.overlay import blend_disc, draw_polyline, draw_ring, sphere_radius_px

Sphere3 = tuple[np.ndarray, float]  # centre (3,) [m], radius [m]
Beliefs = Callable[[], Sequence[Sphere3]]

PATH_COLOR = (240, 200, 0)
TARGET_COLOR = (0, 170, 60)
BELIEF_COLOR = (40, 90, 230)


@dataclass
class EpisodeRecorder:
    """Collects what a demo shows; call it as ``observe(env, info)``."""

    frame_every: int = 2
    render: bool = True
    beliefs: Beliefs | None = None
    times: list[float] = field(default_factory=list)  # [s]
    tool_path: list[np.ndarray] = field(default_factory=list)  # (3,) [m] each
    clearances: list[np.ndarray] = field(default_factory=list)  # (n_obstacles,) [m] each
    frames: list[np.ndarray] = field(default_factory=list)

    def __call__(self, env: gym.Env, info: dict[str, Any]) -> None:
        u = env.unwrapped
        self.times.append(float(u.sim_time))
        self.tool_path.append(np.asarray(u.tool_position(), dtype=np.float64).copy())
        self.clearances.append(u.obstacle_clearances())
        step = len(self.times) - 1
        if self.render and (step % self.frame_every == 0 or info.get("is_success")
                            or info.get("collision")):
            self.frames.append(self._annotated_frame(env))

    def _annotated_frame(self, env: gym.Env) -> np.ndarray:
        u = env.unwrapped
        frame = env.render()
        project = u.project_to_frame
        if self.beliefs is not None:
            for center, radius in self.beliefs():
                c_px = project(np.asarray(center, dtype=np.float64)[None])[0]
                r_px = sphere_radius_px(project, center, radius)
                blend_disc(frame, c_px, r_px, BELIEF_COLOR, alpha=0.25)
                draw_ring(frame, c_px, r_px, BELIEF_COLOR)
        target_px = project(u.goal_position[None])[0]
        draw_ring(frame, target_px, max(sphere_radius_px(project, u.goal_position, 0.15), 4.0),
                  TARGET_COLOR)
        draw_polyline(frame, project(np.asarray(self.tool_path)), PATH_COLOR)
        return frame

    def clearance_table(self) -> np.ndarray:
        """Clearances (T, n_obstacles) [m] over the recorded times."""
        n = max((len(c) for c in self.clearances), default=0)
        return np.asarray([np.pad(c, (0, n - len(c)), constant_values=np.nan)
                           for c in self.clearances]).reshape(len(self.clearances), n)


def plot_clearances(times: Sequence[float], clearances: np.ndarray, title: str = ""):
    """A matplotlib ``Figure``: the arm's clearance to each obstacle [m] against time [s]."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 3.6), layout="constrained")
    ax = fig.add_subplot()
    t = np.asarray(times)
    for i in range(clearances.shape[1]):
        ax.plot(t, clearances[:, i], label=f"obstacle {i}")
    ax.axhline(0.0, color="black", linewidth=1.0, label="contact")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("clearance [m] (capped at 5 m)")
    ax.set_title(title or "arm-obstacle clearance (PyBullet)")
    if clearances.shape[1]:
        ax.legend(loc="upper right", fontsize="small", ncols=2)
    ax.grid(alpha=0.3)
    return fig
