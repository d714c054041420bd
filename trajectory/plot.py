"""One matplotlib figure: positions, velocities, accelerations, jerks per joint vs limits."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from trajectory.base import Trajectory
from trajectory.limits import Limits

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_trajectory(
    trajectory: Trajectory,
    limits: Limits | None = None,
    path: str | Path | None = None,
    rate: float = 200.0,
    joint_names: list[str] | None = None,
    title: str | None = None,
) -> Figure:
    """Draw a 4 x dof grid (rows: q, qd, qdd, qddd; columns: joints) with dashed limit lines.

    matplotlib is imported lazily. The figure is a bare ``matplotlib.figure.Figure``: pyplot's
    state and the backend are left alone (in a notebook, display the returned figure). With
    ``path`` the figure is also saved (PNG, ...). Returns the figure.
    """
    from matplotlib.figure import Figure

    t, smp = trajectory.sample_uniform(rate)
    dof = trajectory.dof
    names = joint_names or [f"joint {j}" for j in range(dof)]
    rows = [("position", smp.positions, None),
            ("velocity", smp.velocities, None if limits is None else limits.max_velocity),
            ("acceleration", smp.accelerations,
             None if limits is None else limits.max_acceleration),
            ("jerk", smp.jerks, None if limits is None else limits.max_jerk)]
    fig = Figure(figsize=(2.6 * dof, 8.0))
    axes = fig.subplots(4, dof, sharex=True, squeeze=False)
    for r, (label, values, lim) in enumerate(rows):
        for j in range(dof):
            ax = axes[r, j]
            ax.plot(t, values[:, j], lw=0.9)
            if lim is not None:
                for sign in (-1.0, 1.0):
                    ax.axhline(sign * lim[j], color="r", ls="--", lw=0.7)
            if r == 0:
                ax.set_title(names[j], fontsize=9)
                ends = np.stack([trajectory.start, trajectory.end])
                ax.plot([0.0, trajectory.duration], ends[:, j], "k.", ms=5)
            if j == 0:
                ax.set_ylabel(label, fontsize=9)
            if r == 3:
                ax.set_xlabel("t [s]", fontsize=9)
            ax.tick_params(labelsize=7)
    fig.suptitle(title or f"trajectory: {trajectory.duration:.2f} s", fontsize=10)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
