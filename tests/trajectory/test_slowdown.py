import numpy as np
import pytest

from trajectory import InfeasibleTrajectoryError, Limits, time_parameterize
from trajectory.slowdown import required_slowdown


def _ratios(traj, limits, dyn):
    _, s = traj.sample_uniform(500)
    tau = dyn(s.positions, s.velocities, s.accelerations)
    return (np.abs(s.velocities) / limits.max_velocity).max(), \
        (np.abs(s.accelerations) / limits.max_acceleration).max(), \
        (np.abs(tau) / limits.max_effort).max()


def test_slowdown_lands_exactly_on_the_binding_limit(arm, walk, toy_dynamics):
    w = walk(arm, 5, seed=4)
    fast = time_parameterize(w, 2.0 * arm.max_velocity, 3.0 * arm.max_acceleration)
    _, s = fast.sample_uniform(500)
    grav = np.abs(toy_dynamics.gravity(s.positions)).max(axis=0)
    limits = Limits(arm.max_velocity, arm.max_acceleration, max_effort=1.5 * grav + 200.0)
    k = required_slowdown(s, limits, toy_dynamics)
    assert k > 1.0
    slow_ratios = _ratios(fast.time_scaled(k), limits, toy_dynamics)
    assert max(slow_ratios) == pytest.approx(1.0, abs=1e-6)
    assert max(_ratios(fast.time_scaled(0.999 * k), limits, toy_dynamics)) > 1.0


def test_gravity_above_effort_limit_is_infeasible(arm, walk, toy_dynamics):
    w = walk(arm, 3, seed=4)
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration)
    _, s = traj.sample_uniform(100)
    limits = Limits(arm.max_velocity, arm.max_acceleration, max_effort=np.full(6, 1.0))
    with pytest.raises(InfeasibleTrajectoryError, match="below the static load"):
        required_slowdown(s, limits, toy_dynamics)
