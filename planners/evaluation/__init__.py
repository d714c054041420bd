"""Evaluating policies: the one episode loop, its summary, tables and JSON records.

Used by ``redarm eval``, ``redarm bench`` (:mod:`planners.reproduction`), the RL callbacks and
the ``benchmarks/`` scripts. Imports nothing of ``planners.rl``.
"""

from planners.evaluation.envs import EnvMakeError, make_env
from planners.evaluation.episodes import EpisodeResult, Policy, evaluate, run_episode
from planners.evaluation.records import json_safe
from planners.evaluation.summary import EvalSummary, StepTimes, summarize
from planners.evaluation.tables import format_table, markdown_table

__all__ = [
    "EnvMakeError",
    "EpisodeResult",
    "EvalSummary",
    "Policy",
    "StepTimes",
    "evaluate",
    "format_table",
    "json_safe",
    "make_env",
    "markdown_table",
    "run_episode",
    "summarize",
]
