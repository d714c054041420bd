"""One configuration (or target) at a time gives what the batch gives, bit for bit, whatever the
input's memory layout, and bad single inputs raise the batched path's errors."""

import numpy as np
import pytest

from redarm_gym.robot import RedArm, UnreachableError


@pytest.fixture(scope="module")
def states(arm: RedArm) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    q = rng.uniform(arm.lower, arm.upper, (300, 6))
    qd = rng.uniform(-1.0, 1.0, (300, 6)) * arm.max_velocity
    qdd = rng.uniform(-1.0, 1.0, (300, 6)) * arm.max_acceleration
    return q, qd, qdd


@pytest.mark.parametrize("method", ["fk", "link_poses", "jacobian", "mass_matrix", "gravity"])
def test_one_configuration_equals_the_batch(arm: RedArm, states: tuple, method: str) -> None:
    q = states[0]
    fn = getattr(arm, method)
    batch = fn(q)
    single = np.array([fn(q[k]) for k in range(len(q))])
    np.testing.assert_array_equal(single, batch)


def test_one_state_inverse_dynamics_equals_the_batch(arm: RedArm, states: tuple) -> None:
    q, qd, qdd = states
    batch = arm.inverse_dynamics(q, qd, qdd)
    single = np.array([arm.inverse_dynamics(q[k], qd[k], qdd[k]) for k in range(len(q))])
    np.testing.assert_array_equal(single, batch)


@pytest.mark.parametrize("split", ["eq9", "min_change"])
@pytest.mark.parametrize("kind", ["pose", "position"])
def test_one_target_ik_equals_the_batch(arm: RedArm, states: tuple, split: str,
                                        kind: str) -> None:
    q = states[0]
    poses = arm.fk(q)
    targets = poses if kind == "pose" else poses[:, :3, 3].copy()
    q_prev = np.roll(q, 1, axis=0)
    for prev in (None, q_prev):
        batch = arm.ik(targets, prev, split=split)
        single = np.array([arm.ik(targets[k], None if prev is None else prev[k], split=split)
                           for k in range(len(q))])
        np.testing.assert_array_equal(single, batch)


def test_any_memory_layout_gives_the_same_values(arm: RedArm, states: tuple) -> None:
    q, qd, qdd = (a[5].copy() for a in states)
    strided = np.zeros(12)
    strided[::2] = q
    read_only = q.copy()
    read_only.setflags(write=False)
    for variant in (strided[::2], read_only, q.tolist(), np.asfortranarray(q[None])[0]):
        np.testing.assert_array_equal(arm.fk(variant), arm.fk(q))
        np.testing.assert_array_equal(arm.jacobian(variant), arm.jacobian(q))
        np.testing.assert_array_equal(arm.inverse_dynamics(variant, qd, qdd),
                                      arm.inverse_dynamics(q, qd, qdd))
        np.testing.assert_array_equal(arm.ik(arm.fk(q), q_prev=variant),
                                      arm.ik(arm.fk(q), q_prev=q))
    np.testing.assert_array_equal(arm.fk(arm.q_home), arm.fk(arm.q_home[None])[0])


def test_single_results_are_fresh_arrays(arm: RedArm, states: tuple) -> None:
    q = states[0][0]
    a, b = arm.fk(q), arm.fk(q)
    a[0, 0] = 99.0
    assert b[0, 0] != 99.0
    assert arm.jacobian(q).flags.writeable and arm.ik(arm.fk(q)).shape == (6,)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_bad_single_values_raise_the_batch_errors(arm: RedArm, bad: float) -> None:
    q = arm.q_home.copy()
    q[3] = bad
    for call in (lambda: arm.fk(q), lambda: arm.link_poses(q), lambda: arm.jacobian(q)):
        with pytest.raises(ValueError, match="q contains NaN or inf values"):
            call()
    zero = np.zeros(6)
    for args, name in (((q, zero, zero), "q"), ((zero, q, zero), "qd"), ((zero, zero, q), "qdd")):
        with pytest.raises(ValueError, match=f"^{name} contains NaN or inf values"):
            arm.inverse_dynamics(*args)
    pose = arm.fk(arm.q_home)
    with pytest.raises(ValueError, match="q_prev contains NaN or inf values"):
        arm.ik(pose, q_prev=q)
    pose[1, 3] = bad
    with pytest.raises(ValueError, match="pose_or_position contains NaN or inf values"):
        arm.ik(pose)


def test_unreachable_single_target(arm: RedArm) -> None:
    far = np.array([20.0, 0.0, 0.0])
    with pytest.raises(UnreachableError, match=r"target \(\) is unreachable: .*d3 \+ d4 outside"):
        arm.ik(far)
    assert np.all(np.isnan(arm.ik(far, errors="nan")))
    with pytest.raises(ValueError, match="rigid transform"):
        arm.ik(np.diag([1.0, 1.0, -1.0, 1.0]))
