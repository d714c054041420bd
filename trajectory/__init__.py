"""Generic trajectory post-processing: waypoints + limits -> timed, jerk-limited trajectory."""
