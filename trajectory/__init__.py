"""Generic trajectory post-processing: waypoints + limits -> timed, jerk-limited trajectory.

Imports nothing of ``redarm_gym`` or ``planners``. Main entry points:
``time_parameterize`` (TOPP-RA, then Ruckig), ``OnlineTracker`` (Ruckig at the control period),
``validate`` (1 kHz checks against limits, path and a space-time clearance callable).
"""

from trajectory.base import Trajectory, TrajectorySample
from trajectory.errors import (
    InfeasibleTrajectoryError,
    InvalidLimitsError,
    InvalidWaypointsError,
    TrajectoryError,
)
from trajectory.export import export_csv, export_npz
from trajectory.limits import Limits
from trajectory.parameterize import time_parameterize
from trajectory.plot import plot_trajectory
from trajectory.tracker import OnlineTracker, TrackerState
from trajectory.validate import ValidationReport, validate
from trajectory.waypoints import polyline_deviation

__all__ = [
    "InfeasibleTrajectoryError",
    "InvalidLimitsError",
    "InvalidWaypointsError",
    "Limits",
    "OnlineTracker",
    "TrackerState",
    "Trajectory",
    "TrajectoryError",
    "TrajectorySample",
    "ValidationReport",
    "export_csv",
    "export_npz",
    "plot_trajectory",
    "polyline_deviation",
    "time_parameterize",
    "validate",
]
