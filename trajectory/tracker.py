"""Online tracking with Ruckig at the control period: follow a trajectory, re-target mid-motion.

Two modes, switchable at any cycle:

* target mode (``set_target``): Ruckig's online ``update`` every cycle towards a fixed state;
* trajectory mode (``set_trajectory``): a Ruckig *merge* from the current state onto the new
  trajectory's state a horizon H ahead (``minimum_duration`` = H, H a multiple of the control
  period, grown until Ruckig reaches it in time), then the trajectory itself, sampled on the
  control grid (precomputed once). After the merge the state equals the reference exactly.

Every commanded state comes from a Ruckig trajectory (velocity/acceleration/jerk limited) or
from the reference, which must respect the same limits (e.g. ``time_parameterize(...,
max_jerk=...)``): no switch violates them, since Ruckig starts from the exact current state.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig, RuckigError
from ruckig import Trajectory as RuckigTrajectory

from trajectory.base import Trajectory
from trajectory.errors import InfeasibleTrajectoryError, TrajectoryError
from trajectory.limits import Limits


class TrackerState(NamedTuple):
    """Commanded state after an update: time [s] since reset and (dof,) arrays."""

    time: float
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class _Mode(enum.Enum):
    """What ``update`` does next."""

    IDLE = enum.auto()  # at rest at the target / the trajectory's end: hold
    TARGET = enum.auto()  # Ruckig's online update towards the target state
    MERGE = enum.auto()  # the precomputed Ruckig merge onto the trajectory
    FOLLOW = enum.auto()  # the trajectory's samples on the control grid


class OnlineTracker:
    """Ruckig-based follower at period ``control_dt`` [s] under velocity/acceleration/jerk limits.

    ``merge_horizon`` [s] (finite, > 0): the first horizon tried when joining a new trajectory.
    Raises :class:`TrajectoryError` for a bad ``control_dt`` or ``merge_horizon``.
    """

    def __init__(self, max_velocity: object, max_acceleration: object, max_jerk: object,
                 control_dt: float = 0.05, merge_horizon: float = 0.5) -> None:
        self.limits = Limits(max_velocity, max_acceleration, max_jerk)
        if not (math.isfinite(control_dt) and control_dt > 0):
            raise TrajectoryError(f"control_dt must be > 0 s, got {control_dt}")
        if not (math.isfinite(merge_horizon) and merge_horizon > 0):
            raise TrajectoryError(f"merge_horizon must be finite and > 0 s, got {merge_horizon}")
        self.control_dt = float(control_dt)
        self.merge_horizon = float(merge_horizon)
        dof = self.limits.dof
        self._otg = Ruckig(dof, self.control_dt)
        self._inp = InputParameter(dof)
        self._out = OutputParameter(dof)
        self._merge = RuckigTrajectory(dof)
        for inp in (self._inp,):
            inp.max_velocity = self.limits.max_velocity
            inp.max_acceleration = self.limits.max_acceleration
            inp.max_jerk = self.limits.max_jerk
        self._mode = _Mode.IDLE
        self.reset(np.zeros(dof))

    @property
    def dof(self) -> int:
        return self.limits.dof

    @property
    def state(self) -> TrackerState:
        """The current commanded state."""
        return TrackerState(self._time, self._p.copy(), self._v.copy(), self._a.copy())

    @property
    def done(self) -> bool:
        """True once the target / the end of the trajectory is reached (at rest)."""
        return self._mode is _Mode.IDLE

    def reset(self, position: object, velocity: object | None = None,
              acceleration: object | None = None) -> None:
        """Set the current state (velocity and acceleration default to 0) and stop."""
        self._p = self._vector(position, "position")
        self._v = np.zeros(self.dof) if velocity is None else self._vector(velocity, "velocity")
        self._a = (np.zeros(self.dof) if acceleration is None
                   else self._vector(acceleration, "acceleration"))
        self._time = 0.0
        self._mode = _Mode.IDLE

    def set_target(self, position: object, velocity: object | None = None) -> None:
        """Go to ``position`` (reaching ``velocity``, default rest) from the current state."""
        inp = self._inp
        inp.current_position, inp.current_velocity, inp.current_acceleration = (
            self._p, self._v, self._a)
        inp.target_position = self._vector(position, "position")
        inp.target_velocity = (np.zeros(self.dof) if velocity is None
                               else self._vector(velocity, "velocity"))
        inp.target_acceleration = np.zeros(self.dof)
        inp.minimum_duration = None
        self._mode = _Mode.TARGET

    def set_trajectory(self, trajectory: Trajectory, start_time: float = 0.0) -> None:
        """Follow ``trajectory`` from its time ``start_time`` [s], merging from the current
        state; the last commanded sample is the trajectory's end (at rest)."""
        if trajectory.dof != self.dof:
            raise TrajectoryError(f"trajectory has {trajectory.dof} joints, tracker {self.dof}")
        dt = self.control_dt
        steps = max(1, math.ceil(self.merge_horizon / dt))
        inp = InputParameter(self.dof)
        inp.max_velocity = self.limits.max_velocity
        inp.max_acceleration = self.limits.max_acceleration
        inp.max_jerk = self.limits.max_jerk
        inp.current_position, inp.current_velocity, inp.current_acceleration = (
            self._p, self._v, self._a)
        otg = Ruckig(self.dof)
        while True:
            tau = start_time + steps * dt
            at_end = tau >= trajectory.duration
            ref = trajectory.sample(min(tau, trajectory.duration))
            inp.target_position = ref.positions
            inp.target_velocity = ref.velocities
            inp.target_acceleration = ref.accelerations
            inp.minimum_duration = None if at_end else steps * dt
            try:
                result = otg.calculate(inp, self._merge)
            except RuckigError as exc:
                raise InfeasibleTrajectoryError(f"Ruckig merge rejected: {exc}") from exc
            if result not in (Result.Working, Result.Finished):
                raise InfeasibleTrajectoryError(f"Ruckig merge failed ({result})")
            if at_end or self._merge.duration <= steps * dt * (1.0 + 1e-9):
                break
            steps = max(steps + 1, math.ceil(self._merge.duration / dt))
        self._merge_steps = math.ceil(self._merge.duration / dt - 1e-9) if at_end else steps
        self._merge_t = 0.0
        n_ref = 0 if at_end else math.ceil((trajectory.duration - tau) / dt - 1e-9)
        times = tau + dt * np.arange(1, n_ref + 1)
        smp = trajectory.sample(times)
        self._check_reference(smp, trajectory.sample(tau).accelerations)
        self._ref = (smp.positions, smp.velocities, smp.accelerations)
        self._ref_i = 0
        self._mode = _Mode.MERGE

    def update(self) -> TrackerState:
        """Advance one control period and return the new commanded state."""
        dt = self.control_dt
        if self._mode is _Mode.TARGET:
            try:
                result = self._otg.update(self._inp, self._out)
            except RuckigError as exc:
                raise InfeasibleTrajectoryError(f"Ruckig update rejected: {exc}") from exc
            if result not in (Result.Working, Result.Finished):
                raise InfeasibleTrajectoryError(f"Ruckig update failed ({result})")
            out = self._out
            self._p = np.array(out.new_position)
            self._v = np.array(out.new_velocity)
            self._a = np.array(out.new_acceleration)
            out.pass_to_input(self._inp)
            if result == Result.Finished:
                self._mode = _Mode.IDLE
        elif self._mode is _Mode.MERGE:
            self._merge_t += dt
            p, v, a = self._merge.at_time(min(self._merge_t, self._merge.duration))
            self._p, self._v, self._a = np.array(p), np.array(v), np.array(a)
            if self._merge_t >= self._merge_steps * dt - 1e-12:
                self._mode = _Mode.FOLLOW if self._ref[0].shape[0] else _Mode.IDLE
        elif self._mode is _Mode.FOLLOW:
            i = self._ref_i
            self._p, self._v, self._a = (x[i].copy() for x in self._ref)
            self._ref_i += 1
            if self._ref_i >= self._ref[0].shape[0]:
                self._mode = _Mode.IDLE
        self._time += dt
        return self.state

    def _check_reference(self, smp, first_acceleration: np.ndarray) -> None:
        """Refuse a reference that would violate the tracker's limits on the control grid
        (e.g. a trajectory timed without ``max_jerk``)."""
        lim, tol = self.limits, 1.0 + 1e-6
        acc = np.vstack([first_acceleration, smp.accelerations])
        jerk = np.abs(np.diff(acc, axis=0)) / self.control_dt
        if (np.any(np.abs(smp.velocities) > lim.max_velocity * tol)
                or np.any(np.abs(smp.accelerations) > lim.max_acceleration * tol)
                or np.any(jerk > lim.max_jerk * tol)):
            raise TrajectoryError(
                "the trajectory exceeds the tracker's velocity/acceleration/jerk limits; "
                "time it with time_parameterize(..., max_jerk=...) and the same limits")

    def _vector(self, value: object, name: str) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.shape != (self.dof,) or not np.all(np.isfinite(arr)):
            raise TrajectoryError(f"{name} must be a finite vector of shape ({self.dof},)")
        return arr.copy()
