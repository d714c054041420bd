"""Exceptions of the env package."""

from __future__ import annotations


class EnvConfigError(ValueError):
    """An invalid env or scenario keyword argument; the message lists what is allowed."""


class ScenarioGenerationError(EnvConfigError):
    """No valid scenario could be drawn for a configuration (obstacles too many or too large to
    keep clear of the start and goal postures); the message names the configuration."""


class InvalidActionError(ValueError):
    """An action of the wrong shape or with NaN/inf entries; the simulation is left unchanged."""
