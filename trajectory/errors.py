"""Exceptions of the trajectory package (all are ``ValueError`` subclasses)."""

from __future__ import annotations


class TrajectoryError(ValueError):
    """Base class of every error raised by :mod:`trajectory`."""


class InvalidWaypointsError(TrajectoryError):
    """The waypoints are malformed: fewer than 2 distinct points, wrong shape, NaN or inf."""


class InvalidLimitsError(TrajectoryError):
    """A limit vector is malformed: wrong shape, NaN, or not strictly positive."""


class InfeasibleTrajectoryError(TrajectoryError):
    """No trajectory satisfies the limits (e.g. an effort limit below the static gravity load)."""
