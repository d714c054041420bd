"""Generic trajectory post-processing: waypoints + limits -> timed, jerk-limited trajectory.

Imports nothing of ``redarm_gym`` or ``planners``. Pipeline of :func:`time_parameterize`:

1. ``waypoints``: repeated consecutive points merged, NaN / too few points rejected;
2. ``path``: corners replaced by C2 quartic blends that stay within ``path_tolerance`` of the
   planner's piecewise-linear path (proof in :mod:`trajectory.path`); reversals become stops;
3. ``topp``: TOPP-RA (the reachability recursion of :mod:`trajectory.reachability`, checked
   against toppra in the tests) with velocity, acceleration and, through a batched rigid-body
   ``inverse_dynamics``, effort limits, all at ``safety`` (0.98) x the limits;
   ``slowdown``: the result is checked between gridpoints (toppra issues #56/#150) and slowed
   uniformly, in closed form, just enough to respect the full limits;
4. ``jerk`` (with ``max_jerk``): Ruckig along the same path, blends at constant speed and lines
   as 1-D Ruckig problems (exact path following, no stop at waypoints, no cloud waypoints).

:class:`OnlineTracker` follows / re-targets at the control period with Ruckig;
:func:`validate` checks any trajectory at 1 kHz (own derivatives and finite differences), its
deviation from the planner's path and a space-time clearance callable; :func:`plot_trajectory`,
:func:`export_csv`, :func:`export_npz` for inspection.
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
