"""``make(name, **params)``: planners by name, imported lazily (OMPL only when asked for)."""

from __future__ import annotations

import importlib

from planners.base import Planner
from planners.errors import PlannerParameterError, UnknownPlannerError

# name -> (module, class); each class documents its parameters.
PLANNERS: dict[str, tuple[str, str]] = {
    "hs-paper": ("planners.hs_paper", "PaperHarmonySearch"),
    "hs": ("planners.hs", "ImprovedHarmonySearch"),
    "pso": ("planners.pso", "BSplinePSO"),
    "rrtstar": ("planners.rrtstar", "RRTStar"),
    "ompl-rrtconnect": ("planners.ompl_planners", "OMPLRRTConnect"),
    "ompl-rrtstar": ("planners.ompl_planners", "OMPLRRTStar"),
    "ompl-informedrrtstar": ("planners.ompl_planners", "OMPLInformedRRTStar"),
}


def planner_names() -> tuple[str, ...]:
    """The registered planner names."""
    return tuple(PLANNERS)


def make(name: str, **params: object) -> Planner:
    """The planner ``name`` built with ``params`` (see each planner class for its parameters)."""
    if name not in PLANNERS:
        raise UnknownPlannerError(
            f"unknown planner {name!r}; valid names: {', '.join(PLANNERS)}")
    module, cls_name = PLANNERS[name]
    cls = getattr(importlib.import_module(module), cls_name)
    try:
        return cls(**params)
    except TypeError as exc:  # an unknown keyword
        raise PlannerParameterError(f"bad parameters for planner {name!r}: {exc}") from exc
