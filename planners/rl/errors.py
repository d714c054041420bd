"""Exceptions of the SB3 baseline; all are ``ValueError`` subclasses with a message that says what
was wrong and what is allowed."""

from __future__ import annotations


class RLError(ValueError):
    """Base class of the errors raised by ``planners.rl``."""


class UnknownAlgorithmError(RLError):
    """The algorithm name is not one of the supported SB3 algorithms."""


class EnvMismatchError(RLError):
    """A saved model was trained on an env with other settings than the one it is used on."""


class CheckpointNotFoundError(RLError):
    """``--resume`` was asked but the output folder holds no checkpoint."""


class ModelFileError(RLError):
    """A model path does not exist or lacks its metadata sidecar."""
