"""The Stable-Baselines3 baseline: training, checkpoints, loading and evaluating policies.

Entry points: :func:`train` with a :class:`TrainConfig` (``redarm train``),
:func:`load_sb3_policy` (``redarm eval --policy sb3:PATH``). The episode loop and
metrics live in :mod:`planners.evaluation` (any policy). SB3 and torch are imported only
when these are used.
"""

from __future__ import annotations

from typing import Any

_EXPORTS = {
    "Algorithm": "algorithms",
    "TrainConfig": "training",
    "TrainResult": "training",
    "train": "training",
    "SB3Policy": "policy",
    "load_sb3_policy": "policy",
    "ModelMetadata": "metadata",
    "RLError": "errors",
    "EnvMismatchError": "errors",
    "UnknownAlgorithmError": "errors",
    "CheckpointNotFoundError": "errors",
    "ModelFileError": "errors",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f"planners.rl.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module 'planners.rl' has no attribute {name!r}")
