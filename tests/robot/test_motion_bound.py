"""The joint-to-Cartesian motion bound holds against the Jacobian (an independent derivation)."""

import numpy as np

from redarm_gym.robot import spec
from redarm_gym.robot.motion_bound import MAX_POINT_SPEED, MOTION_BOUND, joint_motion_bound


def test_tool_speed_per_joint_stays_below_the_bound(arm) -> None:
    rng = np.random.default_rng(31)
    q = rng.uniform(arm.lower, arm.upper, (2000, 6))
    lin = arm.jacobian(q)[:, :3, :]  # (N, 3, 6): tool linear velocity per unit joint rate
    per_joint = np.linalg.norm(lin, axis=1).max(axis=0)
    assert np.all(per_joint <= MOTION_BOUND + 1e-12)
    # and not absurdly loose (the tool origin lies on the roll axis: joint 6 does not move it)
    assert np.all(per_joint[:5] >= 0.3 * MOTION_BOUND[:5])
    tool_speed = np.abs(np.einsum("nij,j->ni", lin, np.sign(rng.normal(size=6))
                                  * arm.max_velocity))
    assert np.linalg.norm(tool_speed, axis=1).max() <= MAX_POINT_SPEED + 1e-12


def test_bound_grows_with_the_prismatic_range() -> None:
    lower = np.array([j.lower for j in spec.JOINTS])
    upper = np.array([j.upper for j in spec.JOINTS])
    assert np.array_equal(joint_motion_bound(lower, upper), MOTION_BOUND)
    longer = upper.copy()
    longer[3] += 1.0  # d4 a metre longer: the joints before it have a longer lever
    wide = joint_motion_bound(lower, longer)
    assert np.all(wide[:2] > MOTION_BOUND[:2]) and np.array_equal(wide[2:], MOTION_BOUND[2:])
