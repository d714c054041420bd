"""CollisionChecker: against an independent numpy evaluation, hierarchy vs brute force, inputs."""

import numpy as np
import pytest

from redarm_gym.collision import Box, CollisionChecker, CollisionQueryError, Sphere, distance
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle, Patrol
from redarm_gym.robot import spec


def reference_clearance(checker: CollisionChecker, q: np.ndarray, obstacles: list) -> np.ndarray:
    """Every pair evaluated with the batched distance wrappers (no pruning, no early exit)."""
    g = checker.geometry
    w = checker.capsules_in_world(q)  # (N, C, 6)
    p0, p1, r = w[..., :3], w[..., 3:], g.radius
    cols = [np.minimum(p0[:, c, 2], p1[:, c, 2]) - r[c] for c in g.floor_capsules]
    for a, b in g.self_pairs:
        cols.append(distance.capsule_capsule(p0[:, a], p1[:, a], r[a], p0[:, b], p1[:, b], r[b]))
    for ob in obstacles:
        for c in range(g.n_capsules):
            if isinstance(ob, Sphere):
                cols.append(distance.capsule_sphere(p0[:, c], p1[:, c], r[c], ob.center, ob.radius))
            else:
                cols.append(distance.capsule_box(p0[:, c], p1[:, c], r[c], ob.center,
                                                 ob.rotation, ob.half_extents))
    return np.min(cols, axis=0) - checker.margin


def test_geometry_follows_spec(checker: CollisionChecker) -> None:
    g = checker.geometry
    assert g.n_capsules == sum(len(li.capsules) for li in (spec.BASE, *spec.LINKS))
    assert all(g.link[c] not in spec.FLOOR_EXCLUDED for c in g.floor_capsules)
    pairs = {(int(g.link[a]), int(g.link[b])) for a, b in g.self_pairs}
    assert not pairs & spec.SELF_COLLISION_EXCLUDED
    assert len(pairs) == 21 - len(spec.SELF_COLLISION_EXCLUDED)


def test_capsules_follow_link_poses(arm, checker: CollisionChecker) -> None:
    q = np.random.default_rng(3).uniform(arm.lower, arm.upper, (50, 6))
    w = checker.capsules_in_world(q)
    frames = arm.link_poses(q)
    g = checker.geometry
    for c in range(g.n_capsules):
        T = np.broadcast_to(np.eye(4), (50, 4, 4)) if g.link[c] == 0 else frames[:, g.link[c] - 1]
        np.testing.assert_allclose(w[:, c, :3], T[:, :3, :3] @ g.p0[c] + T[:, :3, 3], atol=1e-12)
        np.testing.assert_allclose(w[:, c, 3:], T[:, :3, :3] @ g.p1[c] + T[:, :3, 3], atol=1e-12)


def test_clearance_matches_reference_and_in_collision(arm, checker, make_scene) -> None:
    rng = np.random.default_rng(4)
    for n_obs in (0, 1, 3, 12):
        obs = make_scene(rng, n_obs)
        q = rng.uniform(arm.lower, arm.upper, (3000, 6))
        c = checker.clearance(q, obs)
        np.testing.assert_allclose(c, reference_clearance(checker, q, obs), atol=1e-9)
        np.testing.assert_array_equal(checker.in_collision(q, obs), c < 0)
    assert 0.05 < (c < 0).mean() < 0.95


def test_hierarchy_prunes_with_identical_answers(arm, make_scene) -> None:
    rng = np.random.default_rng(5)
    obs = make_scene(rng, 60)
    q = rng.uniform(arm.lower, arm.upper, (2000, 6))
    tree, brute = CollisionChecker(arm), CollisionChecker(arm, use_hierarchy=False)
    for query in ("in_collision", "clearance"):
        t0, b0 = tree.n_primitive_tests, brute.n_primitive_tests
        a = getattr(tree, query)(q, obs)
        b = getattr(brute, query)(q, obs)
        np.testing.assert_array_equal(a, b)
        n_tree, n_brute = tree.n_primitive_tests - t0, brute.n_primitive_tests - b0
        assert n_tree <= n_brute / 4, (query, n_tree, n_brute)
    assert tree.n_box_tests > 0 and brute.n_box_tests == 0
    assert tree.n_checks == brute.n_checks == 4000


def test_margin_inflates_every_pair(arm, make_scene) -> None:
    rng = np.random.default_rng(6)
    obs = make_scene(rng, 4)
    q = rng.uniform(arm.lower, arm.upper, (2000, 6))
    c0 = CollisionChecker(arm).clearance(q, obs)
    inflated = CollisionChecker(arm, margin=0.1)
    np.testing.assert_allclose(inflated.clearance(q, obs), c0 - 0.1, atol=1e-12)
    np.testing.assert_array_equal(inflated.in_collision(q, obs), c0 < 0.1)


def test_shapes_and_single_configuration(arm, checker) -> None:
    obs = [Sphere(center=(3, 0, 2), radius=1.0)]
    assert checker.in_collision(arm.q_home, obs).shape == ()
    assert checker.clearance(arm.q_home, obs).shape == ()
    q = np.broadcast_to(arm.q_home, (4, 5, 6))
    assert checker.clearance(q, obs).shape == (4, 5)
    assert not checker.in_collision(arm.q_home, [])  # the home posture is free
    tool = arm.fk(arm.q_home)[:3, 3]
    near = [Sphere(center=tool, radius=0.1)]
    assert checker.in_collision(arm.q_home, (o for o in near))  # any iterable of obstacles
    assert checker.clearance(arm.q_home) > 0


def test_floor_clearance_hand_computed(arm, checker) -> None:
    """Boom horizontal (theta2 = -90 deg), wrist pointing down (theta5 = 90 deg): the tool flange
    is at z = d1 - |d6| = 0.30 m and the tool capsule (radius 0.18 m) is the lowest part."""
    q = arm.q_home.copy()
    q[1], q[4] = -np.pi / 2, np.pi / 2
    tool_radius = spec.LINKS[-1].capsules[0].radius
    expected = spec.D1 + spec.D6 - tool_radius
    assert np.isclose(checker.clearance(q), expected, atol=1e-12)
    lowered = CollisionChecker(arm, margin=expected + 0.01)  # inflate past the floor gap
    assert lowered.in_collision(q) and not checker.in_collision(q)
    # a sphere at the tool flange collides, one far away does not
    tool = arm.fk(arm.q_home)[:3, 3]
    assert checker.in_collision(arm.q_home, [Sphere(center=tool, radius=0.05)])
    assert not checker.in_collision(arm.q_home, [Box(center=(-20, 0, 5), half_extents=(1, 1, 1))])


@pytest.mark.parametrize("n_static", [1, 10])  # 10: enough obstacles for the tree path
def test_moving_obstacles_need_times_and_match_snapshots(arm, checker, n_static) -> None:
    lo, hi = np.array([-12.0, -12, 0]), np.array([12.0, 12, 12])
    tool = arm.fk(arm.q_home)[:3, 3]
    obs = [
        MovingObstacle(Sphere(center=tool + np.array([2.0, 0, 0]), radius=0.5),
                       ConstantVelocity((-0.5, 0, 0), lo, hi)),
        MovingObstacle(Box(center=(0, 3, 1), half_extents=(0.3, 0.3, 0.3)),
                       Patrol([[0, 3, 1], [0, 6, 1]], 0.4)),
        *[Sphere(center=(-3, 0.8 * k, 1), radius=0.4) for k in range(n_static)],
    ]
    rng = np.random.default_rng(7)
    q = rng.uniform(arm.lower, arm.upper, (300, 6))
    q[:100] = arm.q_home
    t = rng.uniform(0, 10, 300)
    with pytest.raises(CollisionQueryError, match="times is required"):
        checker.in_collision(q, obs)
    got = checker.clearance(q, obs, times=t)
    snap = np.array([
        checker.clearance(q[i], [o.state_at(t[i]) if isinstance(o, MovingObstacle) else o
                                 for o in obs]) for i in range(len(q))
    ])
    np.testing.assert_allclose(got, snap, atol=1e-12)
    np.testing.assert_array_equal(checker.in_collision(q, obs, times=t), got < 0)
    one = checker.clearance(q, obs, times=4.0)
    np.testing.assert_allclose(one, checker.clearance(q, [o.state_at(4.0) if
                                                            isinstance(o, MovingObstacle) else o
                                                            for o in obs]))
    assert checker.in_collision(arm.q_home, obs, times=4.0)  # the sphere reached the tool
    assert not checker.in_collision(arm.q_home, obs[:1], times=0.0)
    brute = CollisionChecker(arm, use_hierarchy=False)
    np.testing.assert_array_equal(brute.clearance(q, obs, times=t), got)


def test_bad_input(arm, checker) -> None:
    obs = [Sphere(center=(3, 0, 2), radius=1.0)]
    q = arm.q_home.copy()
    q[2] = np.nan
    with pytest.raises(CollisionQueryError, match="NaN"):
        checker.in_collision(q, obs)
    with pytest.raises(CollisionQueryError, match=r"shape \(\.\.\., 6\)"):
        checker.clearance(np.zeros((3, 5)), obs)
    with pytest.raises(CollisionQueryError, match="Q must be a numeric array"):
        checker.in_collision("home", obs)
    with pytest.raises(CollisionQueryError, match=r"shape \(\.\.\., 6\)"):
        checker.capsules_in_world(1.0)
    with pytest.raises(CollisionQueryError, match="sequence of obstacles"):
        checker.in_collision(arm.q_home, obs[0])
    with pytest.raises(CollisionQueryError, match="Sphere, Box or MovingObstacle"):
        checker.in_collision(arm.q_home, ["sphere"])
    with pytest.raises(CollisionQueryError, match="margin"):
        CollisionChecker(arm, margin=-0.1)
    moving = [MovingObstacle(obs[0])]
    with pytest.raises(CollisionQueryError, match="batch shape"):
        checker.in_collision(np.zeros((4, 6)) + arm.q_home, moving, times=np.zeros(3))
    with pytest.raises(ValueError, match="radius"):
        Sphere(center=(0, 0, 0), radius=-0.5)
    with pytest.raises(ValueError, match="half_extents"):
        Box(center=(0, 0, 0), half_extents=(1, -1, 1))


def test_per_configuration_times_are_chunked(arm, checker, monkeypatch) -> None:
    from redarm_gym.collision import checker as checker_module

    lo, hi = np.array([-12.0, -12, 0]), np.array([12.0, 12, 12])
    obs = [MovingObstacle(Sphere(center=(4, 1, 3), radius=1.0),
                          ConstantVelocity((-0.3, 0.2, 0.1), lo, hi))]
    rng = np.random.default_rng(12)
    q = rng.uniform(arm.lower, arm.upper, (1000, 6))
    t = rng.uniform(0, 30, 1000)
    whole = checker.clearance(q, obs, times=t)
    monkeypatch.setattr(checker_module, "_CHUNK", 64)
    np.testing.assert_array_equal(checker.clearance(q, obs, times=t), whole)
    assert checker.in_collision(np.zeros((0, 6)), obs, times=np.zeros(0)).shape == (0,)


def test_workspace_walls(arm, make_scene) -> None:
    rng = np.random.default_rng(14)
    obs = make_scene(rng, 2)
    q = rng.uniform(arm.lower, arm.upper, (2000, 6))
    low, high = np.array([-np.inf, -3.0, -np.inf]), np.array([6.0, np.inf, 7.5])
    walled = CollisionChecker(arm, workspace=(low, high))
    plain = CollisionChecker(arm)
    w = plain.capsules_in_world(q)
    moving = plain.geometry.link > 0
    r = plain.geometry.radius[moving]
    ends = w[:, moving]
    lo_ends = np.minimum(ends[..., :3], ends[..., 3:]) - r[:, None]
    hi_ends = np.maximum(ends[..., :3], ends[..., 3:]) + r[:, None]
    to_walls = np.minimum((lo_ends - low).min(axis=(1, 2)), (high - hi_ends).min(axis=(1, 2)))
    want = np.minimum(plain.clearance(q, obs), to_walls)
    np.testing.assert_allclose(walled.clearance(q, obs), want, atol=1e-12)
    np.testing.assert_array_equal(walled.in_collision(q, obs), want < 0)
    assert (to_walls < 0).any() and (to_walls > 0).any()
    assert walled.in_collision(q, obs).sum() > plain.in_collision(q, obs).sum()
    with pytest.raises(CollisionQueryError, match="workspace"):
        CollisionChecker(arm, workspace=((0, 0, 0), (1, -1, 1)))


def test_single_configuration_fast_path_equals_the_batch(arm, make_scene) -> None:
    """A C-contiguous float64 (6,) array takes the compiled single path: same answers, bit for
    bit, as the batched query and as other spellings of the same configuration."""
    rng = np.random.default_rng(21)
    checker = CollisionChecker(arm)
    obs = make_scene(rng, 3)
    q = rng.uniform(arm.lower, arm.upper, (200, 6))
    batch_clear, batch_hit = checker.clearance(q, obs), checker.in_collision(q, obs)
    n0 = checker.n_checks
    single = np.array([checker.clearance(row, obs) for row in q])
    hits = np.array([checker.in_collision(row, obs) for row in q])
    assert checker.n_checks - n0 == 400
    assert single.tobytes() == batch_clear.tobytes() and np.array_equal(hits, batch_hit)
    wide = np.zeros((200, 12))
    wide[:, ::2] = q  # a strided (6,) view (compiled too), then a list: the general path
    assert np.array([checker.clearance(row, obs) for row in wide[:, ::2]]).tobytes() \
        == batch_clear.tobytes()
    assert checker.clearance(list(q[0]), obs) == batch_clear[0]
    assert isinstance(checker.in_collision(q[0], obs), np.ndarray)
    for value in (np.nan, np.inf):
        bad = q[0].copy()
        bad[4] = value
        with pytest.raises(CollisionQueryError, match="Q contains NaN or inf values"):
            checker.clearance(bad, obs)
        with pytest.raises(CollisionQueryError, match="q_a or q_b contains NaN or inf values"):
            checker.edge_in_collision(q[0], bad, obs)


@pytest.mark.parametrize("n_obs", [0, 3, 12])
@pytest.mark.parametrize("options", [{}, {"margin": 0.05}, {"use_hierarchy": False},
                                     {"workspace": ((-3.0, -3.0, 0.0), (3.0, 3.0, 4.0))}])
def test_flat_single_path_equals_the_batch(arm, make_scene, n_obs, options) -> None:
    """The one-configuration query reads everything from the flat buffers of ``flat.pack``: for
    every scene size (12 obstacles: the dual-tree descent) and checker option the same bits as
    the batched query, and the same exact-test count."""
    rng = np.random.default_rng(23 + n_obs)
    checker = CollisionChecker(arm, **options)
    obs = tuple(make_scene(rng, n_obs))
    q = rng.uniform(arm.lower - 0.3, arm.upper + 0.3, (150, 6))
    for query in (checker.clearance, checker.in_collision):
        tests0 = checker.n_primitive_tests
        batch = query(q, obs)
        tests_batch = checker.n_primitive_tests - tests0
        single = np.array([query(row, obs) for row in q])
        assert single.tobytes() == batch.tobytes()
        assert checker.n_primitive_tests - tests0 == 2 * tests_batch


def test_obstacle_cache_never_returns_stale_packings(arm) -> None:
    """The packed obstacles are keyed by the identity of the elements: a list edited in place,
    or a new obstacle where an old one was, is packed anew."""
    checker = CollisionChecker(arm)
    tool = arm.fk(arm.q_home)[:3, 3]
    far, near = Sphere(center=(0.0, 9.0, 9.0), radius=0.3), Sphere(center=tool, radius=0.2)
    obs = [far]
    assert not checker.in_collision(arm.q_home, obs)
    obs[0] = near  # same list object, other content
    assert checker.in_collision(arm.q_home, obs)
    obs.append(far)
    assert checker.in_collision(arm.q_home, obs)
    obs[:] = [Sphere(center=(0.0, 9.0, 9.0), radius=0.3)]
    assert not checker.in_collision(arm.q_home, obs)
    assert not checker.edge_in_collision(arm.q_home, arm.q_home, obs)
    for _ in range(20):  # more distinct sets than the cache holds, each answered afresh
        obs = [Sphere(center=tool, radius=0.2)]
        assert checker.in_collision(arm.q_home, obs)
    for center, hit in (((0.0, 9.0, 9.0), False), (tool, True), ((0.0, 9.0, 9.0), False)):
        tup = (Sphere(center=center, radius=0.2),)  # a new tuple each time: packed anew
        assert bool(checker.in_collision(arm.q_home, tup)) is hit
        assert bool(checker.in_collision(arm.q_home, tup)) is hit  # the same tuple again
        assert bool(checker.clearance(arm.q_home, tup) < 0) is hit


def test_edge_single_path_beyond_the_limits_widens_the_weights(arm, make_scene) -> None:
    """Ends outside the joint limits leave the compiled single path for the widened bound: the
    same verdicts as the batched edge check, which widens over all ends."""
    rng = np.random.default_rng(22)
    checker = CollisionChecker(arm)
    obs = make_scene(rng, 3, (0.2, 0.8))
    qa = rng.uniform(arm.lower, arm.upper, (40, 6))
    qb = qa + rng.normal(scale=0.05, size=(40, 6)) * (arm.upper - arm.lower)
    qb[:, 2] = arm.upper[2] + 0.3  # d3 past its upper limit
    single = np.array([checker.edge_in_collision(a, b, obs) for a, b in zip(qa, qb, strict=True)])
    for i in range(40):  # one edge at a time, so the widening is per edge as in single calls
        assert checker.edges_in_collision(qa[i:i + 1], qb[i:i + 1], obs)[0] == single[i]
