"""Export a sampled trajectory to CSV or NPZ."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trajectory.base import Trajectory


def sampled_columns(trajectory: Trajectory, rate: float = 1000.0) -> dict[str, np.ndarray]:
    """``{"t": (N,), "q": (N, dof), "qd", "qdd", "qddd"}`` sampled at ``rate`` [Hz]."""
    t, smp = trajectory.sample_uniform(rate)
    return {"t": t, "q": smp.positions, "qd": smp.velocities, "qdd": smp.accelerations,
            "qddd": smp.jerks}


def export_npz(trajectory: Trajectory, path: str | Path, rate: float = 1000.0) -> Path:
    """Write t, q, qd, qdd, qddd (and the waypoints if known) to ``path`` (.npz)."""
    cols = sampled_columns(trajectory, rate)
    wps = trajectory.waypoints
    if wps is not None:
        cols["waypoints"] = np.asarray(wps)
    path = Path(path)
    np.savez_compressed(path, **cols)
    return path


def export_csv(trajectory: Trajectory, path: str | Path, rate: float = 1000.0) -> Path:
    """Write one row per sample: t, q0..q{n}, qd0.., qdd0.., qddd0.. (header line included)."""
    cols = sampled_columns(trajectory, rate)
    dof = trajectory.dof
    header = ["t"] + [f"{name}{j}" for name in ("q", "qd", "qdd", "qddd") for j in range(dof)]
    data = np.column_stack([cols["t"], cols["q"], cols["qd"], cols["qdd"], cols["qddd"]])
    path = Path(path)
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    return path
