"""The chunked (structure-of-arrays) Newton-Euler recursion behind the batched
``inverse_dynamics``: Pinocchio's ``rnea`` on the same URDF, and the one-state kernel bit for bit,
at chunk boundaries and outside the joint ranges."""

import numpy as np
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.dh_rows import CHUNK

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip package `pin`, dev extra) missing")


def states(arm: RedArm, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """In-range states, a third with angles and rates far outside the ranges, and a rest state."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    qd = rng.uniform(-1.0, 1.0, (n, 6)) * arm.max_velocity
    qdd = rng.uniform(-1.0, 1.0, (n, 6)) * arm.max_acceleration
    wide = slice(n // 3, 2 * n // 3)
    q[wide, [0, 1, 4, 5]] = rng.uniform(-20.0, 20.0, q[wide, [0, 1, 4, 5]].shape)
    qd[wide] *= 5.0
    if n >= 2:
        q[-1], qd[-1], qdd[-1] = arm.q_home, 0.0, 0.0
    return q, qd, qdd


@pytest.mark.parametrize("n", [1, CHUNK - 1, CHUNK, CHUNK + 1, 2 * CHUNK + 5])
def test_batched_rnea_equals_pinocchio_and_one_state_at_a_time(arm: RedArm, n: int) -> None:
    q, qd, qdd = states(arm, n, seed=n)
    tau = arm.inverse_dynamics(q, qd, qdd)
    np.testing.assert_array_equal(
        tau, np.array([arm.inverse_dynamics(q[k], qd[k], qdd[k]) for k in range(n)]))
    model = pin.buildModelFromUrdf(str(arm.urdf_path()))
    data = model.createData()
    ref = np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(n)])
    np.testing.assert_allclose(tau, ref, rtol=1e-10, atol=1e-9 * np.abs(ref).max())


def test_gravity_and_bias_use_the_same_recursion(arm: RedArm) -> None:
    q, qd, _ = states(arm, CHUNK + 3, seed=5)
    zeros = np.zeros_like(q)
    np.testing.assert_array_equal(arm.gravity(q), arm.inverse_dynamics(q, zeros, zeros))
    np.testing.assert_array_equal(arm.bias(q, qd), arm.inverse_dynamics(q, qd, zeros))
