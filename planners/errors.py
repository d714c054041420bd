"""Exceptions of the planners package: every one is a ``ValueError`` with a clear message."""

from __future__ import annotations


class PlannerError(ValueError):
    """Base class of the planners' input errors."""


class UnknownPlannerError(PlannerError):
    """``planners.make`` / ``make_policy`` got a name that is not registered."""


class PlannerParameterError(PlannerError):
    """A planner or policy parameter (or a ``plan`` argument) is out of its allowed range."""


class ProblemError(PlannerError):
    """A ``Problem`` is malformed (shapes, bounds, start or goal outside the joint limits)."""
