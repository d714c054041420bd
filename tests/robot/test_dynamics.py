"""Newton-Euler dynamics against PyBullet, the identity tau = M qdd + h, energy, effort margins."""

import itertools

import numpy as np
import pybullet
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.spec import GRAVITY


def _states(arm: RedArm, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    qd = rng.uniform(-2.0, 2.0, (n, 6)) * arm.max_velocity
    qdd = rng.uniform(-2.0, 2.0, (n, 6)) * arm.max_acceleration
    return q, qd, qdd


def test_inverse_dynamics_equals_pybullet(arm: RedArm, sim: tuple[int, int]) -> None:
    cid, body = sim
    q, qd, qdd = _states(arm, 1000, 0)
    tau = arm.inverse_dynamics(q, qd, qdd)
    ref = np.array([pybullet.calculateInverseDynamics(body, q[k].tolist(), qd[k].tolist(),
                                                      qdd[k].tolist(), physicsClientId=cid)
                    for k in range(len(q))])
    # relative to each joint's typical magnitude (single entries can cross zero)
    scale = np.abs(ref).max(axis=0)
    assert np.all(np.abs(tau - ref) <= 1e-6 * np.maximum(np.abs(ref), 1e-3 * scale))


def test_mass_matrix_equals_pybullet_and_is_spd(arm: RedArm, sim: tuple[int, int]) -> None:
    cid, body = sim
    q = _states(arm, 100, 1)[0]
    mass = arm.mass_matrix(q)
    for k in range(len(q)):
        ref = np.asarray(pybullet.calculateMassMatrix(body, q[k].tolist(), physicsClientId=cid))
        np.testing.assert_allclose(mass[k], ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    np.testing.assert_allclose(mass, mass.transpose(0, 2, 1), atol=1e-9)
    assert np.all(np.linalg.eigvalsh(mass) > 0)


def test_tau_equals_m_qdd_plus_h(arm: RedArm) -> None:
    q, qd, qdd = _states(arm, 2000, 2)
    tau = arm.inverse_dynamics(q, qd, qdd)
    h = arm.bias(q, qd)
    np.testing.assert_allclose(tau, np.einsum("nij,nj->ni", arm.mass_matrix(q), qdd) + h,
                               rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(h, arm.coriolis(q, qd) + arm.gravity(q), rtol=1e-12, atol=1e-8)
    np.testing.assert_allclose(arm.gravity(q), arm.inverse_dynamics(q, 0 * q, 0 * q))


def test_coriolis_power_equals_kinetic_energy_rate(arm: RedArm) -> None:
    """qd . C(q, qd) qd = 1/2 qd^T (dM/dt) qd, with dM/dt by central differences along qd."""
    q, qd, _ = _states(arm, 500, 3)
    h = 1e-6
    m_dot = (arm.mass_matrix(q + h * qd) - arm.mass_matrix(q - h * qd)) / (2 * h)
    lhs = np.einsum("ni,ni->n", qd, arm.coriolis(q, qd))
    rhs = 0.5 * np.einsum("ni,nij,nj->n", qd, m_dot, qd)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-5, atol=1e-4)


def test_gravity_is_the_potential_gradient(arm: RedArm) -> None:
    """g(q) = dV/dq with V = -sum_i m_i GRAVITY . p_ci(q) (independent of the recursion)."""
    from redarm_gym.robot.dynamics import COM, MASS

    q = _states(arm, 200, 4)[0]

    def potential(qs: np.ndarray) -> np.ndarray:
        frames = arm.link_poses(qs)
        p_c = np.einsum("nlij,lj->nli", frames[..., :3, :3], COM) + frames[..., :3, 3]
        return -np.einsum("l,nli,i->n", MASS, p_c, GRAVITY)

    grad = np.zeros_like(q)
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = 1e-6
        grad[:, i] = (potential(q + dq) - potential(q - dq)) / 2e-6
    np.testing.assert_allclose(arm.gravity(q), grad, rtol=1e-6, atol=1e-3)


def test_max_effort_exceeds_worst_static_gravity_load_by_1_5(arm: RedArm) -> None:
    grid = np.array(list(itertools.product(*[np.linspace(lo, hi, 7)
                                             for lo, hi in zip(arm.lower, arm.upper,
                                                               strict=True)])))
    q = np.concatenate([grid, np.random.default_rng(5).uniform(arm.lower, arm.upper,
                                                               (20_000, 6))])
    worst = np.abs(arm.gravity(q)).max(axis=0)
    assert np.all(arm.max_effort >= 1.5 * worst), arm.max_effort / np.maximum(worst, 1e-12)
    assert worst[1] > 1e5  # the luffing joint carries the boom: the check is not vacuous


def test_dynamics_batches_and_broadcasts(arm: RedArm) -> None:
    q, qd, qdd = _states(arm, 12, 6)
    tau = arm.inverse_dynamics(q.reshape(3, 4, 6), qd.reshape(3, 4, 6), qdd.reshape(3, 4, 6))
    assert tau.shape == (3, 4, 6)
    np.testing.assert_allclose(tau.reshape(12, 6), arm.inverse_dynamics(q, qd, qdd))
    np.testing.assert_allclose(arm.inverse_dynamics(q[0], np.zeros(6), np.zeros(6)),
                               arm.gravity(q[0]))
    assert arm.inverse_dynamics(q, np.zeros(6), np.zeros(6)).shape == (12, 6)
    assert arm.mass_matrix(q.reshape(2, 6, 6)).shape == (2, 6, 6, 6)
    assert arm.bias(q[0], qd[0]).shape == (6,)


@pytest.mark.parametrize(("args", "match"), [
    ((np.zeros(6), np.zeros(5), np.zeros(6)), "qd must have shape"),
    ((np.zeros(6), np.zeros(6), np.full(6, np.nan)), "qdd contains NaN"),
    ((np.zeros((3, 6)), np.zeros((2, 6)), np.zeros(6)), "do not broadcast"),
    ((np.full(6, np.inf), np.zeros(6), np.zeros(6)), "q contains NaN"),
])
def test_inverse_dynamics_rejects_bad_input(arm: RedArm, args: tuple, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        arm.inverse_dynamics(*args)


@pytest.mark.parametrize("method", ["mass_matrix", "gravity", "coriolis", "bias"])
def test_other_dynamics_methods_reject_bad_input(arm: RedArm, method: str) -> None:
    fn = getattr(arm, method)
    extra = () if method in ("mass_matrix", "gravity") else (np.zeros(6),)
    with pytest.raises(ValueError, match="q must have shape"):
        fn(np.zeros(4), *extra)
    if extra:
        with pytest.raises(ValueError, match="qd contains NaN"):
            fn(np.zeros(6), np.full(6, np.nan))
