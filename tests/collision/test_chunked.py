"""Batched queries by chunks (``chunked.query_chunk``: each cheap test vectorised over a chunk
of configurations) against the one-configuration query: the same bits and the same numbers of
exact and box tests, on every path a chunk takes (walls, few obstacles with their AABB tests,
brute force, the hierarchy, obstacles moving per configuration, a margin)."""

import numpy as np
import pytest

from redarm_gym.collision import Box, CollisionChecker, Sphere, kernel
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle
from redarm_gym.robot import RedArm, dh_rows


def counted(checker: CollisionChecker, query: str, q: np.ndarray, obstacles: list,
            times: np.ndarray | None) -> tuple[np.ndarray, tuple[int, int]]:
    """The answers of ``query`` and the exact / box tests it ran."""
    before = checker.n_primitive_tests, checker.n_box_tests
    out = getattr(checker, query)(q, obstacles, times=times)
    return out, (checker.n_primitive_tests - before[0], checker.n_box_tests - before[1])


def one_at_a_time(checker: CollisionChecker, query: str, q: np.ndarray, obstacles: list,
                  times: np.ndarray | None) -> tuple[np.ndarray, tuple[int, int]]:
    answers, tests = [], np.zeros(2, dtype=np.int64)
    for k in range(len(q)):
        out, n = counted(checker, query, q[k], obstacles, None if times is None else times[k])
        answers.append(out)
        tests += n
    return np.array(answers), (int(tests[0]), int(tests[1]))


def scene(arm: RedArm, kind: str, rng: np.random.Generator) -> list:
    tool = arm.fk(arm.q_home)[:3, 3]
    near = [Sphere(tool + np.array([0.5, 0.0, 0.0]), 0.6), Box((2.0, 3.0, 2.0), (0.5, 0.8, 0.4)),
            Sphere((-1.5, 4.0, 1.0), 0.5)]
    if kind == "many":  # enough obstacles for the hierarchy
        return near + [Sphere(c, 0.4) for c in rng.uniform((-6, -6, 0), (6, 6, 6), (9, 3))]
    if kind == "moving":
        box = (np.array([-12.0, -12, 0]), np.array([12.0, 12, 12]))
        return [MovingObstacle(near[0], ConstantVelocity((-0.5, 0.2, 0.0), *box)), *near[1:]]
    return near


@pytest.mark.parametrize(("kind", "options"), [
    ("few", {}),
    ("few", {"margin": 0.05}),
    ("few", {"workspace": ((-np.inf, -3.0, -np.inf), (6.0, np.inf, 7.5))}),
    ("few", {"use_hierarchy": False}),
    ("many", {}),
    ("many", {"use_hierarchy": False}),
    ("moving", {}),
])
@pytest.mark.parametrize("query", ["in_collision", "clearance"])
def test_chunks_answer_as_one_configuration_at_a_time(arm: RedArm, kind: str, options: dict,
                                                       query: str) -> None:
    rng = np.random.default_rng(5)
    n = 2 * dh_rows.CHUNK + 5  # two full chunks and a short one
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    q[:20] = arm.q_home + rng.normal(scale=0.02, size=(20, 6))  # near the first obstacle
    obstacles = scene(arm, kind, rng)
    times = rng.uniform(0.0, 10.0, n) if kind == "moving" else None
    checker = CollisionChecker(arm, **options)
    batch, batch_tests = counted(checker, query, q, obstacles, times)
    single, single_tests = one_at_a_time(checker, query, q, obstacles, times)
    assert batch.dtype == single.dtype
    np.testing.assert_array_equal(batch.view(np.uint8), single.view(np.uint8))  # the bits
    assert batch_tests == single_tests
    hit = checker.in_collision(q, obstacles, times=times)
    assert 0 < hit.sum() < n  # both answers occur


@pytest.mark.parametrize("n", [5, dh_rows.CHUNK + 9])  # one at a time, and by chunks
def test_query_below_is_the_clearance_capped_at_the_ceiling(arm: RedArm, n: int) -> None:
    """``kernel.query_below``: min(clearance, ceiling) [m], the clearance's own bits below the
    ceiling, with no more exact tests than the uncapped query (fewer over many)."""
    rng = np.random.default_rng(9)
    checker = CollisionChecker(arm, margin=0.02)
    obstacles = scene(arm, "few", rng)
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    clear = checker.clearance(q, obstacles)
    ceiling = rng.uniform(0.0, 0.5, n)
    packed = checker._packed(obstacles)
    a, o = checker.arm_arrays, packed.arrays
    out = np.empty(n)
    counters = np.zeros(2, dtype=np.int64)
    kernel.query_below(q, a, o, packed.center0, checker.margin, True, ceiling, out, counters,
                       kernel.scratch(a, o, dh_rows.CHUNK), kernel.scratch(a, o, 0))
    below = clear < ceiling
    assert 0 < below.sum() < n
    np.testing.assert_array_equal(out[below], clear[below])
    np.testing.assert_allclose(out[~below], ceiling[~below], rtol=0, atol=1e-15)
    before = checker.n_primitive_tests
    checker.clearance(q, obstacles)
    uncapped = checker.n_primitive_tests - before
    assert counters[0] <= uncapped
    assert n < dh_rows.CHUNK or counters[0] < uncapped
