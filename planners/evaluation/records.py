"""JSON-safe values and append-only JSON-lines files of finished work items."""

from __future__ import annotations

import math

import numpy as np


def json_safe(obj: object) -> object:
    """``obj`` with inf/NaN floats as None (strict JSON), tuples as lists, numpy scalars as
    Python numbers."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        return json_safe(obj.item())
    return obj
