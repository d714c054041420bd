"""The one summary of evaluated episodes: rates, means and step-time percentiles."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from planners.evaluation.episodes import EpisodeResult


@dataclass(frozen=True)
class StepTimes:
    """Percentiles of the wall-clock time of all ``predict`` calls [ms]."""

    median: float
    p99: float
    max: float

    @classmethod
    def of(cls, times_ms: Sequence[float]) -> StepTimes:
        if not len(times_ms):
            return cls(math.nan, math.nan, math.nan)
        t = np.asarray(times_ms, dtype=float)
        return cls(float(np.median(t)), float(np.percentile(t, 99)), float(t.max()))


@dataclass(frozen=True)
class EvalSummary:
    """Aggregate of a list of :class:`EpisodeResult` (rates in [0, 1], times in s)."""

    policy: str
    episodes: int
    success_rate: float
    collision_rate: float
    timeout_rate: float
    mean_length: float  # control steps
    mean_sim_time: float  # [s] over all episodes
    mean_motion_time: float  # [s] simulated time to success, over successful episodes
    mean_wall_time: float  # [s] per episode
    mean_path_length: float  # over successful episodes (NaN if none)
    mean_return: float
    step_time_ms: StepTimes
    failed_seeds: tuple[int, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (NaN as None, tuples as lists)."""
        out = asdict(self)
        out["failed_seeds"] = list(self.failed_seeds)
        out["step_time_ms"] = {k: (None if math.isnan(v) else v)
                               for k, v in out["step_time_ms"].items()}
        return {k: (None if isinstance(v, float) and math.isnan(v) else v)
                for k, v in out.items()}


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def summarize(name: str, results: Sequence[EpisodeResult]) -> EvalSummary:
    """Rates and means of ``results``; motion time and path length over successes only."""
    n = len(results)
    if n == 0:
        raise ValueError("summarize needs at least one episode")
    succ = [r for r in results if r.success]
    return EvalSummary(
        policy=name,
        episodes=n,
        success_rate=len(succ) / n,
        collision_rate=sum(r.collision for r in results) / n,
        timeout_rate=sum(r.timeout for r in results) / n,
        mean_length=_mean([r.length for r in results]),
        mean_sim_time=_mean([r.sim_time for r in results]),
        mean_motion_time=_mean([r.sim_time for r in succ]),
        mean_wall_time=_mean([r.wall_time for r in results]),
        mean_path_length=_mean([r.path_length for r in succ]),
        mean_return=_mean([r.episode_return for r in results]),
        step_time_ms=StepTimes.of([t for r in results for t in r.step_times_ms]),
        failed_seeds=tuple(sorted(r.seed for r in results if not r.success)),
    )
