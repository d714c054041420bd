"""Moving obstacles: closed-form motion checked against step-by-step integration and invariants."""

import numpy as np
import pytest

from redarm_gym.collision import Box, GeometryError, Sphere
from redarm_gym.collision.obstacles import (
    ConstantVelocity,
    MovingObstacle,
    Patrol,
    Static,
    random_obstacles,
)

LO = np.array([-2.0, -1.0, 0.0])
HI = np.array([3.0, 2.0, 4.0])


def integrate_reflecting(c0, v, lo, hi, dt, n):
    """Reference: Euler steps with elastic reflection at the bounds (exact on straight lines)."""
    c, v = np.array(c0, float), np.array(v, float)
    out = [c.copy()]
    for _ in range(n):
        c = c + v * dt
        for k in range(3):
            while c[k] > hi[k] or c[k] < lo[k]:
                if c[k] > hi[k]:
                    c[k] = 2 * hi[k] - c[k]
                else:
                    c[k] = 2 * lo[k] - c[k]
                v[k] = -v[k]
        out.append(c.copy())
    return np.array(out)


def test_static_stays() -> None:
    ob = MovingObstacle(Sphere(center=(1, 2, 3), radius=0.5), Static())
    t = np.linspace(-5, 5, 7)
    np.testing.assert_array_equal(ob.position_at(t), np.tile([1.0, 2, 3], (7, 1)))
    np.testing.assert_array_equal(ob.velocity_at(2.0), np.zeros(3))
    assert ob.max_speed == 0.0


def test_constant_velocity_matches_integration() -> None:
    c0, v = np.array([0.5, 0.0, 1.0]), np.array([1.7, -0.9, 2.3])
    ob = MovingObstacle(Sphere(center=c0, radius=0.3), ConstantVelocity(v, LO, HI))
    dt, n = 0.01, 3000
    ref = integrate_reflecting(c0, v, LO, HI, dt, n)
    t = dt * np.arange(n + 1)
    np.testing.assert_allclose(ob.position_at(t), ref, atol=1e-9)
    # stays inside bounds, speed preserved, velocity = finite difference of position
    pos = ob.position_at(t)
    assert np.all(pos >= LO - 1e-12) and np.all(pos <= HI + 1e-12)
    vel = ob.velocity_at(t)
    np.testing.assert_allclose(np.abs(vel), np.tile(np.abs(v), (n + 1, 1)))
    tm = t[:-1] + 0.5 * dt
    fd = (ob.position_at(tm + 1e-6) - ob.position_at(tm - 1e-6)) / 2e-6
    np.testing.assert_allclose(fd, ob.velocity_at(tm), atol=1e-5)


def test_constant_velocity_scalar_and_batched_agree() -> None:
    ob = MovingObstacle(Sphere(center=(0, 0, 1), radius=0.3),
                        ConstantVelocity((0.4, 0.2, -0.3), LO, HI))
    t = np.array([[0.0, 12.3], [100.0, 7.7]])
    batched = ob.position_at(t)
    assert batched.shape == (2, 2, 3)
    for i in range(2):
        for j in range(2):
            np.testing.assert_allclose(ob.position_at(float(t[i, j])), batched[i, j])
    assert ob.position_at(0.5).shape == (3,)


def test_constant_velocity_zero_axis_and_start_check() -> None:
    ob = MovingObstacle(Sphere(center=(0, 0, 1), radius=0.3),
                        ConstantVelocity((1.0, 0.0, 0.0), LO, (3.0, 2.0, 4.0)))
    np.testing.assert_allclose(ob.position_at(np.linspace(0, 50, 11))[:, 1:], [[0.0, 1.0]] * 11)
    with pytest.raises(GeometryError, match="outside the bounds"):
        MovingObstacle(Sphere(center=(5, 0, 1), radius=0.3), ConstantVelocity((1, 0, 0), LO, HI))
    with pytest.raises(GeometryError, match="bounds_low must be < bounds_high"):
        ConstantVelocity((1, 0, 0), (0, 0, 0), (0, 1, 1))


def test_patrol_back_and_forth() -> None:
    pts = np.array([[0.0, 0, 1], [2.0, 0, 1], [2.0, 3, 1]])  # length 5
    ob = MovingObstacle(Box(center=pts[0], half_extents=(0.2, 0.3, 0.4)), Patrol(pts, 0.5))
    assert ob.motion.period == pytest.approx(20.0)
    np.testing.assert_allclose(ob.position_at(0.0), pts[0])
    np.testing.assert_allclose(ob.position_at(4.0), pts[1])
    np.testing.assert_allclose(ob.position_at(10.0), pts[2])
    np.testing.assert_allclose(ob.position_at(16.0), pts[1])
    np.testing.assert_allclose(ob.position_at(2.0), [1.0, 0, 1])
    np.testing.assert_allclose(ob.position_at(13.0), [2.0, 1.5, 1])
    t = np.linspace(0, 60, 601)
    np.testing.assert_allclose(ob.position_at(t), ob.position_at(t + 20.0), atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ob.velocity_at(t), axis=-1), 0.5)
    np.testing.assert_allclose(ob.velocity_at(2.0), [0.5, 0, 0])
    np.testing.assert_allclose(ob.velocity_at(13.0), [0, -0.5, 0])
    tm = np.linspace(0.05, 39.95, 400) + 0.013
    fd = (ob.position_at(tm + 1e-6) - ob.position_at(tm - 1e-6)) / 2e-6
    np.testing.assert_allclose(fd, ob.velocity_at(tm), atol=1e-5)


def test_state_at_translates_without_rotation() -> None:
    rot = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    box = Box(center=(0, 0, 1), half_extents=(0.1, 0.2, 0.3), rotation=rot)
    ob = MovingObstacle(box, ConstantVelocity((0.5, 0, 0), LO, HI))
    st = ob.predict(2.0)
    assert isinstance(st, Box)
    np.testing.assert_allclose(st.center, [1.0, 0, 1])
    np.testing.assert_array_equal(st.rotation, rot)
    np.testing.assert_array_equal(st.half_extents, box.half_extents)
    sp = MovingObstacle(Sphere(center=(0, 0, 1), radius=0.4)).state_at(3.0)
    assert isinstance(sp, Sphere) and sp.radius == 0.4
    with pytest.raises(GeometryError, match="one time"):
        ob.state_at(np.array([1.0, 2.0]))


def test_bad_inputs() -> None:
    with pytest.raises(GeometryError, match="radius"):
        Sphere(center=(0, 0, 0), radius=-1.0)
    with pytest.raises(GeometryError, match="points"):
        Patrol([[0, 0, 0]], 1.0)
    with pytest.raises(GeometryError, match="speed"):
        Patrol([[0, 0, 0], [1, 0, 0]], 0.0)
    with pytest.raises(GeometryError, match="differ"):
        Patrol([[0, 0, 0], [0, 0, 0]], 1.0)
    with pytest.raises(GeometryError, match="points\\[0\\]"):
        MovingObstacle(Sphere(center=(1, 0, 0), radius=1.0), Patrol([[0, 0, 0], [1, 0, 0]], 1.0))
    with pytest.raises(GeometryError, match="velocity"):
        ConstantVelocity((np.nan, 0, 0), LO, HI)
    with pytest.raises(GeometryError, match="Sphere or a Box"):
        MovingObstacle("ball", Static())  # type: ignore[arg-type]
    ob = MovingObstacle(Sphere(center=(0, 0, 1), radius=0.4))
    with pytest.raises(GeometryError, match="time must be finite"):
        ob.position_at(np.nan)
    with pytest.raises(AttributeError):
        ob.shape = Sphere(center=(0, 0, 2), radius=0.4)  # type: ignore[misc]


def test_random_obstacles_reproducible() -> None:
    a = random_obstacles(np.random.default_rng(7), 12, LO, HI)
    b = random_obstacles(np.random.default_rng(7), 12, LO, HI)
    t = np.linspace(0, 30, 31)
    for x, y in zip(a, b, strict=True):
        assert type(x.shape) is type(y.shape) and type(x.motion) is type(y.motion)
        np.testing.assert_array_equal(x.position_at(t), y.position_at(t))
    assert {type(o.motion) for o in a} == {Static, ConstantVelocity, Patrol}
    for o in a:
        pos = o.position_at(t)
        assert np.all(pos >= LO - 1e-9) and np.all(pos <= HI + 1e-9)


def test_importable_first_in_a_fresh_interpreter() -> None:
    """obstacles -> collision primitives must not cycle back through the checker."""
    import subprocess
    import sys

    code = "import redarm_gym.collision.obstacles; import redarm_gym.collision"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
