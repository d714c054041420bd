"""Exceptions of the robot model."""

from __future__ import annotations


class UnreachableError(ValueError):
    """A tool target that no configuration inside the joint limits reaches; says which limit."""
