"""The batched pieces of ``hs`` equal the straightforward loops they replaced."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

import planners
from planners import hs_kernels
from planners.base import EdgeMemo
from planners.hs import _Batch
from planners.paths import SWEEP_WEIGHTS, segment_lengths, shortcut
from planners.result import path_cost
from planners.static_world import StaticWorld
from redarm_gym.collision import CollisionChecker, Sphere


def _reference_objective(planner, problem, harmonies, n_via):
    """hs's objective written as loops: harmony by harmony, segment by segment."""
    f, free = [], []
    for x in harmonies:
        path = np.vstack([problem.start, x.reshape(n_via, 6), problem.goal])
        samples, weights = [], []
        for k, (a, b) in enumerate(itertools.pairwise(path)):
            m = int(min(64, max(2, np.ceil(np.sum(np.abs(b - a) * SWEEP_WEIGHTS)
                                           / planner.resolution))))
            for i in range(m):
                samples.append(a + (i + 0.5) / m * (b - a))
                weights.append(1.0 / m)
            if k < n_via:  # the via point at its end weighs as one of its samples
                samples.append(b)
                weights.append(1.0 / m)
        clear = problem.checker.clearance(np.array(samples), problem.obstacles)
        if planner.clearance_objective:
            violation = np.sum(np.maximum(0.0, planner.margin - clear) * weights)
        else:
            violation = np.mean(clear <= 0.0)
        f.append(path_cost(path) + planner.penalty * violation)
        free.append(bool(np.all(clear > 0.0)))
    return np.array(f), np.array(free)


def _harmonies(problem, n, n_via, seed):
    """Via points near the straight line (some free, some not) and uniform ones."""
    rng = np.random.default_rng(seed)
    low, high = np.tile(problem.lower, n_via), np.tile(problem.upper, n_via)
    frac = (np.arange(1, n_via + 1) / (n_via + 1))[:, None]
    line = (problem.start + frac * (problem.goal - problem.start)).ravel()
    x = np.vstack([line + rng.normal(0.0, 0.25, (n // 2, 6 * n_via)) * (high - low),
                   rng.uniform(low, high, (n - n // 2, 6 * n_via))])
    return np.clip(x, low, high)


@pytest.mark.parametrize("n_via", [1, 2, 3])
@pytest.mark.parametrize("clearance_objective", [True, False])
def test_batch_objective_equals_the_loops(blocked_problem, n_via, clearance_objective):
    planner = planners.make("hs", clearance_objective=clearance_objective)
    x = _harmonies(blocked_problem, 16, n_via, seed=n_via)
    f_ref, free_ref = _reference_objective(planner, blocked_problem, x, n_via)
    assert free_ref.any() and not free_ref.all()  # both kinds are exercised
    batch = _Batch(planner, blocked_problem, x, n_via)
    # Scored piecewise, in any order and with repeats, the values are those of one pass.
    for idx in ([5, 2], [2, 11, 0], list(range(16))):
        f, free = batch.objective(np.array(idx))
        np.testing.assert_allclose(f, f_ref[idx], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(free, free_ref[idx])
    np.testing.assert_array_equal(batch.cost, path_cost(batch.paths))
    np.testing.assert_array_equal(batch.paths[:, 1:-1].reshape(16, -1), x)


def test_batch_scores_each_harmony_once(blocked_problem):
    planner = planners.make("hs")
    x = _harmonies(blocked_problem, 8, 1, seed=4)
    batch = _Batch(planner, blocked_problem, x, 1)
    checker = blocked_problem.checker
    n0 = checker.n_checks
    batch.objective(np.array([1, 3]))
    # m samples on each of its 2 segments and the via point
    assert checker.n_checks - n0 == batch.m[[1, 3]].sum() + 2
    batch.objective(np.arange(8))
    assert checker.n_checks - n0 == batch.m.sum() + 8
    assert batch.m.min() >= 2 and batch.m.max() <= 64 and len(set(batch.m.ravel())) > 1


@pytest.mark.parametrize("seed", range(6))
def test_feasible_best_first_is_the_sorted_order_with_less_scoring(blocked_problem, seed):
    planner = planners.make("hs")
    x = _harmonies(blocked_problem, 16, 1 + seed % 3, seed=10 + seed)
    f_ref, free_ref = _reference_objective(planner, blocked_problem, x, 1 + seed % 3)
    expected = sorted(((float(f_ref[i]), i) for i in np.flatnonzero(free_ref)),
                      key=lambda c: c[0])
    batch = _Batch(planner, blocked_problem, x, 1 + seed % 3)
    first = next(batch.feasible_best_first())
    assert first == expected[0]
    lazily_scored = int(batch._scored.sum())
    # The best feasible harmony's objective is below the path cost of every unscored one.
    assert np.all(batch.cost[~batch._scored] > first[0])
    assert list(_Batch(planner, blocked_problem, x, 1 + seed % 3).feasible_best_first()) \
        == expected
    assert lazily_scored < 16  # (these seeds) the search needed only part of them


def _reference_shortcut(path, edge_free, rng, n_random):
    """``paths.shortcut`` written plainly (np.linalg.norm, np.diff, a list of segment pairs)."""
    path = np.asarray(path, dtype=np.float64)
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not edge_free(path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    path = np.asarray(out)
    for u_i, u_j, si, sj in rng.random((n_random, 4)):
        if len(path) < 3:
            break
        n = len(path) - 1
        pairs = [(i, j) for i in range(n) for j in range(n) if i != j]  # ordered, distinct
        i, j = sorted(pairs[int(u_i * n) * (n - 1) + int(u_j * (n - 1))])
        a = path[i] + si * (path[i + 1] - path[i])
        b = path[j] + sj * (path[j + 1] - path[j])
        old = (np.linalg.norm(path[i + 1] - a) + np.sum(np.linalg.norm(
            np.diff(path[i + 1:j + 1], axis=0), axis=1)) + np.linalg.norm(b - path[j]))
        if np.linalg.norm(b - a) >= old - 1e-9 or not edge_free(a, b):
            continue
        path = np.concatenate([path[:i + 1], [a, b], path[j + 1:]])
        keep = np.ones(len(path), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9
        keep[-1] = True
        path = path[keep]
    return path


@pytest.mark.parametrize("seed", range(5))
def test_shortcut_equals_the_reference(blocked_problem, seed):
    p = blocked_problem
    rng = np.random.default_rng(seed)
    via = rng.uniform(p.lower, p.upper, (4, 6))
    path = np.vstack([p.start, via, p.goal])

    def edge_free(a, b):
        return not p.checker.edge_in_collision(a, b, p.obstacles)

    got = shortcut(path, edge_free, np.random.default_rng(seed), 20)
    ref = _reference_shortcut(path, edge_free, np.random.default_rng(seed), 20)
    np.testing.assert_array_equal(got, ref)


@pytest.mark.parametrize("seed", range(5))
def test_shortcut_keeps_a_free_path_free_and_never_longer(seed):
    """A ball in joint space between start and goal; the input path goes round it."""
    rng = np.random.default_rng(seed)
    start, goal = rng.normal(size=6), rng.normal(size=6)
    mid, gap = 0.5 * (start + goal), np.linalg.norm(goal - start)
    side = rng.normal(size=6)
    side -= side @ (goal - start) / gap**2 * (goal - start)
    side *= gap / np.linalg.norm(side)
    path = np.vstack([start, start + side, mid + side, goal + side, goal])

    def edge_free(a, b):  # the segment a-b stays out of the ball around mid
        t = np.clip((mid - a) @ (b - a) / max((b - a) @ (b - a), 1e-300), 0.0, 1.0)
        return np.linalg.norm(a + t * (b - a) - mid) > 0.3 * gap

    assert all(edge_free(a, b) for a, b in itertools.pairwise(path))
    assert not edge_free(start, goal)
    got = shortcut(path, edge_free, rng, 20)
    assert path_cost(got) < path_cost(path)
    np.testing.assert_array_equal(got[[0, -1]], path[[0, -1]])
    assert all(edge_free(a, b) for a, b in itertools.pairwise(got))


def test_segment_lengths_equal_norms():
    path = np.random.default_rng(0).normal(size=(7, 6))
    np.testing.assert_array_equal(segment_lengths(path),
                                  np.linalg.norm(np.diff(path, axis=0), axis=1))


class _CountingChecker(CollisionChecker):
    """A subclass with its own edge check: the memo must call it, not the compiled shortcut."""

    def __init__(self, arm):
        super().__init__(arm)
        self.edge_calls = 0

    def edge_in_collision(self, q_a, q_b, obstacles=(), times=None):
        self.edge_calls += 1
        return super().edge_in_collision(q_a, q_b, obstacles, times)


def test_edge_memo_gives_the_checkers_verdicts(blocked_problem, checker, arm):
    p = blocked_problem
    rng = np.random.default_rng(0)
    ends = rng.uniform(p.lower, p.upper, (40, 6))
    ends[:4] = np.linspace(p.start, p.goal, 4)  # short free and blocked pieces of the line
    ends[5] = p.upper + 0.2  # outside the limits: the checker's own path
    memo = EdgeMemo(checker)
    verdicts = []
    for a, b in itertools.pairwise(ends):
        ref = checker.edge_in_collision(a, b, p.obstacles)
        assert memo.edge_in_collision(a, b, p.obstacles) == ref
        assert memo.edge_in_collision(a.copy(), b.copy(), p.obstacles) == ref  # memo hit
        verdicts.append(ref)
    assert any(verdicts) and not all(verdicts)
    lean = EdgeMemo(checker)
    edge_free = lean.edge_free_among(p.obstacles)
    for (a, b), hit in zip(itertools.pairwise(ends), verdicts, strict=True):
        assert edge_free(a, b) == (not hit)
        assert lean.edge_in_collision(a, b, p.obstacles) == hit  # the same memo
    assert len(lean._memo) == len(verdicts)
    counting = _CountingChecker(arm)
    sub = EdgeMemo(counting)
    assert sub.edge_in_collision(p.start, p.goal, p.obstacles) \
        == checker.edge_in_collision(p.start, p.goal, p.obstacles)
    assert counting.edge_calls == 1


@pytest.mark.parametrize("compiled", [True, False])
def test_hs_keeps_the_verified_path_when_the_shortened_one_fails_the_checker(
        blocked_problem, arm, monkeypatch, compiled):
    """A shortened path the checker cannot prove (here: the blocked straight line) is not
    returned; hs falls back to the verified path it shortened. ``compiled``: the plain checker's
    compiled shortcut; else a checker subclass, which takes ``paths.shortcut``."""
    import planners.hs as hs

    p = blocked_problem
    seen = []

    def bad_shortcut(path, edge_free, rng, n_random, out_of_time):
        seen.append(np.array(path))
        return np.stack([path[0], path[-1]])

    def bad_kernel(path, draws, ends_blocked, edge, lowest):
        seen.append(np.array(path))
        return np.stack([path[0], path[-1]]), np.zeros(1, dtype=bool), 0, 0

    planner = planners.make("hs")  # built first: its kernels load once, unpatched
    if compiled:  # the separate kernels (the one-call common plan has its own inside)
        monkeypatch.setattr(hs.ImprovedHarmonySearch, "checks_ends", lambda self, world: False)
        monkeypatch.setattr(hs.hs_kernels, "shortcut_kernel", bad_kernel)
    else:
        monkeypatch.setattr(hs, "shortcut", bad_shortcut)
        p = dataclasses.replace(p, checker=_CountingChecker(arm))
    result = planner.plan(p, time_budget=30.0, max_iterations=300, seed=3)
    assert result.success, result.message
    assert len(seen) == 1
    np.testing.assert_array_equal(result.waypoints, seen[0])
    assert p.checker.edge_in_collision(p.start, p.goal, p.obstacles)


@pytest.mark.parametrize("seed", range(5))
def test_compiled_shortcut_equals_the_python_one(blocked_problem, seed):
    """``hs_kernels.shortcut_kernel`` gives ``paths.shortcut``'s path, and the segments it
    reports proven are free by the checker."""
    p = blocked_problem
    world = StaticWorld.of(p.checker, p.obstacles)
    rng = np.random.default_rng(seed)
    path = np.vstack([p.start, rng.uniform(p.lower, p.upper, (4, 6)), p.goal])

    def edge_free(a, b):
        return not p.checker.edge_in_collision(a, b, p.obstacles)

    ref = shortcut(path, edge_free, np.random.default_rng(seed), 20)
    draws = np.random.default_rng(seed).random((20, 4))
    unknown = np.full(len(path) - 1, -np.inf)  # no clearance bounds of the input's checks
    got, proven, status, samples = hs_kernels.shortcut_kernel(path, draws, False, world.edge,
                                                              unknown)
    assert status == hs_kernels.EDGE_FREE and samples > 0
    np.testing.assert_array_equal(got, ref)
    assert proven.shape == (len(got) - 1,)
    assert all(edge_free(a, b) for (a, b), ok in zip(itertools.pairwise(got), proven,
                                                     strict=True) if ok)


@pytest.mark.parametrize("clearance_objective", [True, False])
def test_compiled_objective_equals_the_numpy_one(blocked_problem, clearance_objective):
    p = blocked_problem
    planner = planners.make("hs", clearance_objective=clearance_objective)
    world = StaticWorld.of(p.checker, p.obstacles)
    for n_via in (1, 2, 3):
        x = _harmonies(p, 16, n_via, seed=20 + n_via)
        ref = _Batch(planner, p, x, n_via)
        fast = _Batch(planner, p, x, n_via, world)
        n0 = p.checker.n_checks
        idx = np.array([3, 0, 9])
        np.testing.assert_array_equal(fast.objective(idx)[0], ref.objective(idx)[0])
        assert p.checker.n_checks - n0 == 2 * (ref.m[idx].sum() + 3 * n_via)
        f_ref, free_ref = ref.objective(np.arange(16))
        f, free = fast.objective(np.arange(16))
        np.testing.assert_array_equal(f, f_ref)
        np.testing.assert_array_equal(free, free_ref)
        assert free.any() and not free.all()


def test_first_blocked_gives_the_checkers_verdicts(blocked_problem):
    p = blocked_problem
    world = StaticWorld.of(p.checker, p.obstacles)
    rng = np.random.default_rng(1)
    path = np.vstack([np.linspace(p.start, p.goal, 4), rng.uniform(p.lower, p.upper, (5, 6))])
    path[6] = p.upper + 0.1  # outside the limits: decided by edge_free (the checker's path)
    asked = []

    def edge_free(a, b):
        asked.append((a, b))
        return not p.checker.edge_in_collision(a, b, p.obstacles)

    verdicts = [p.checker.edge_in_collision(a, b, p.obstacles)
                for a, b in itertools.pairwise(path)]
    assert any(verdicts) and not all(verdicts)
    for first_skipped in range(len(path) - 1):
        skip = np.zeros(len(path) - 1, dtype=bool)
        skip[:first_skipped] = True
        hits = [k for k in range(first_skipped, len(path) - 1) if verdicts[k]]
        assert world.first_blocked(path, skip, edge_free) == (hits[0] if hits else -1)
    assert asked  # the segments beyond the limits went to the checker
    assert StaticWorld.of(_CountingChecker(p.checker.arm), p.obstacles) is None


def _random_segment(p, rng):
    """A segment inside the joint limits: a uniform start, a normal step of random scale."""
    a = rng.uniform(p.lower, p.upper)
    step = rng.normal(0.0, 0.3, 6) * (p.upper - p.lower) * rng.uniform(0.01, 1.0)
    return a, np.clip(a + step, p.lower, p.upper)


def test_breadth_first_edge_check_gives_the_checkers_verdicts(blocked_problem):
    """``hs_kernels``' level-batched bisection decides every segment as the checker's
    depth-first kernel does; a free segment takes the same samples (the whole tree)."""
    p = blocked_problem
    world = StaticWorld.of(p.checker, p.obstacles)
    rng = np.random.default_rng(7)
    hits = frees = 0
    for _ in range(300):
        a, b = _random_segment(p, rng)
        n0 = p.checker.n_checks
        ref = p.checker.edge_in_collision(a, b, p.obstacles)
        ref_samples = p.checker.n_checks - n0
        status, samples = hs_kernels._edge(a, b, world.edge)
        assert status == (hs_kernels.EDGE_HIT if ref else hs_kernels.EDGE_FREE)
        if not ref:
            assert samples == ref_samples
        hits, frees = hits + ref, frees + (not ref)
    assert hits > 20 and frees > 20
    beyond = hs_kernels._edge(p.start, p.upper + 0.1, world.edge)
    assert beyond == (hs_kernels.EDGE_BEYOND_LIMITS, 0)


def test_pieces_settled_by_a_proofs_clearance_bound_are_free_by_the_checker(blocked_problem):
    """``_edges_in``'s lowest bounds the clearance all along a free segment (asked exactly at
    points on it), and a piece of it that ``_settled_free`` passes on that bound (as the
    shortcutting counts pieces as proven) is free by the checker's own edge check; a bound
    below half the checker's resolution settles nothing."""
    p = blocked_problem
    world = StaticWorld.of(p.checker, p.obstacles)
    works = hs_kernels._scratches(world.edge)
    rng = np.random.default_rng(5)
    settled = declined = 0
    for _ in range(150):
        a, b = _random_segment(p, rng)
        status, _, lowest = hs_kernels._edge_in(a, b, world.edge, works)
        if status != hs_kernels.EDGE_FREE:
            continue
        s = np.linspace(0.0, 1.0, 41)[:, None]
        assert np.all(p.checker.clearance(a + s * (b - a), p.obstacles) >= lowest - 1e-9)
        for s0, s1 in np.sort(rng.uniform(0.0, 1.0, (4, 2)), axis=1):
            qa, qb = a + s0 * (b - a), a + s1 * (b - a)
            if hs_kernels._settled_free(qa, qb, lowest, world.edge):
                settled += 1
                assert not p.checker.edge_in_collision(qa, qb, p.obstacles)
            else:
                declined += 1
        assert not hs_kernels._settled_free(a, b, 0.4 * world.edge[3], world.edge)
    assert settled > 100 and declined > 0


def test_edges_checked_together_beyond_the_working_room_give_the_checkers_verdicts(
        blocked_problem):
    """More segments (and open intervals) than the buffers of ``_scratches`` hold: ``_edges``
    takes arrays of its own and still decides each segment as the checker does."""
    p = blocked_problem
    world = StaticWorld.of(p.checker, p.obstacles)
    rng = np.random.default_rng(11)
    n = 3 * hs_kernels._EDGE_ROOM_SEGMENTS
    qa = rng.uniform(p.lower, p.upper, (n, 6))
    qb = np.clip(qa + rng.normal(0.0, 0.2, (n, 6)) * (p.upper - p.lower), p.lower, p.upper)
    status, samples = hs_kernels._edges(qa, qb, world.edge)
    ref = [p.checker.edge_in_collision(a, b, p.obstacles) for a, b in zip(qa, qb, strict=True)]
    assert [s == hs_kernels.EDGE_HIT for s in status] == ref
    assert any(ref) and not all(ref)
    assert samples > hs_kernels._EDGE_ROOM_INTERVALS  # more intervals than the room


@pytest.mark.parametrize("n_points", [2, 3, 5, 8, 9, 12])
def test_compiled_path_cost_is_path_cost_bit_for_bit(n_points):
    """``hs_kernels._path_cost`` sums as numpy does (the same bits) below 8 segments and
    declines (NaN) from there, where numpy sums pairwise."""
    rng = np.random.default_rng(n_points)
    weights = np.array([1.0, 1.0, 1.0, 1.0, 0.5, 2.0])
    for _ in range(200):
        path = rng.normal(0.0, 1.0, (n_points, 6)) * rng.uniform(0.01, 10.0)
        cost = hs_kernels._path_cost(path, weights)
        if n_points - 1 >= 8:
            assert np.isnan(cost)
        else:
            assert cost == path_cost(path, weights)


def test_edge_memo_answers_a_noted_paths_segments_without_the_checker(blocked_problem, arm):
    """``remember_free``'s segments enter the memo on its first miss: asked later, each is
    free without a checker call, by either entry point, and a miss still asks the checker."""
    p = blocked_problem
    counting = _CountingChecker(arm)
    memo = EdgeMemo(counting)
    path = np.linspace(p.start, p.goal, 5)
    memo.remember_free(path, p.obstacles)
    free_among = memo.edge_free_among(p.obstacles)
    assert free_among(path[1].copy(), path[2].copy()) and counting.edge_calls == 0
    for a, b in itertools.pairwise(path):
        assert not memo.edge_in_collision(a, b, p.obstacles)
    assert counting.edge_calls == 0
    other = path.copy()
    other[2] += 0.1
    memo.remember_free(other, p.obstacles)  # the first path's segments stay remembered
    assert not memo.edge_in_collision(path[0], path[1], p.obstacles)
    assert not memo.edge_in_collision(other[1], other[2], p.obstacles)
    assert counting.edge_calls == 0
    memo.edge_in_collision(p.start, p.goal + 0.05, p.obstacles)
    assert counting.edge_calls == 1


def _v1_problems(seeds):
    """Frozen Avoid-v1 problems (tuning seeds), the static benchmark's scenarios."""
    import gymnasium as gym

    import redarm_gym  # noqa: F401 - registers the env ids

    def frozen(env, seed):
        env.reset(seed=seed)
        return planners.Problem.from_env(env, frozen=True)

    env = gym.make("redarm_gym/Avoid-v1")
    try:
        return [frozen(env, s) for s in seeds]
    finally:
        env.close()


def _plans(planner, problems, seeds, **kwargs):
    return [planner.plan(p, time_budget=60.0, max_iterations=300, seed=s, **kwargs)
            for p, s in zip(problems, seeds, strict=True)]


def test_one_call_common_plan_equals_the_separate_kernels(monkeypatch, blocked_problem, arm,
                                                          checker):
    """``hs_kernels.first_plan`` (ends, direct edge, first run, shortcut, check in one call)
    gives the paths, costs, sample counts and messages of the kernels called one by one: on
    env scenarios (among them some whose first run fails and the search goes on), a free
    direct edge, colliding ends, an end outside the checker's limits (its fallback), and
    without the direct edge or the shortcutting."""
    import planners.hs as hs

    seeds = list(range(12))
    problems = _v1_problems(seeds)
    start, goal = blocked_problem.start, blocked_problem.goal
    free = dataclasses.replace(blocked_problem, obstacles=())
    blocked_end = dataclasses.replace(
        blocked_problem, obstacles=(*blocked_problem.obstacles,
                                    Sphere(center=arm.fk(goal)[:3, 3], radius=0.2)))
    outside = start.copy()
    outside[0] = arm.lower[0] - 1e-10  # within the problem's tolerance, beyond the checker's
    beyond = dataclasses.replace(blocked_problem, start=outside)
    extra = [free, blocked_end, beyond, blocked_problem]
    cases = [({}, problems + extra, [*seeds, 0, 1, 2, 3]),
             ({"direct_edge": False}, [*problems[:4], free], [*seeds[:4], 0]),
             ({"shortcut": False}, problems[:4], seeds[:4])]
    kinds = []
    first_plan = hs.ImprovedHarmonySearch._first_plan

    def spy(self, *args):
        kind, value = first_plan(self, *args)
        kinds.append(kind)
        return kind, value

    monkeypatch.setattr(hs.ImprovedHarmonySearch, "_first_plan", spy)
    for params, probs, case_seeds in cases:
        fused = _plans(planners.make("hs", **params), probs, case_seeds)
        with monkeypatch.context() as m:
            m.setattr(hs.ImprovedHarmonySearch, "checks_ends", lambda self, world: False)
            apart = _plans(planners.make("hs", **params), probs, case_seeds)
        for a, b in zip(fused, apart, strict=True):
            assert (a.success, a.message, a.n_collision_checks) == \
                (b.success, b.message, b.n_collision_checks)
            np.testing.assert_array_equal(a.waypoints, b.waypoints)
            assert a.cost == b.cost
        if len(probs) == len(problems) + len(extra):
            assert [r.message for r in fused[len(problems):]] == [
                "", "start or goal in collision", "", ""]
            assert len(fused[len(problems)].waypoints) == 2  # the free direct edge
    # every outcome: the plan, the direct edge, a first run that found nothing (the search
    # went on), the fallback; and colliding ends (raised, in no list)
    assert {"path", "direct", "run", "none"} <= set(kinds)


def test_edge_memo_path_check_gives_the_segment_checks_verdict(blocked_problem, arm):
    """``EdgeMemo.path_is_free``: the path last noted free passes at once; any other path (the
    same one moved, a blocked one, one waypoint) gets ``paths.path_is_free``'s verdict."""
    from planners.paths import path_is_free

    p = blocked_problem
    counting = _CountingChecker(arm)
    memo = EdgeMemo(counting)
    free = planners.make("hs").plan(p, time_budget=30.0, max_iterations=300, seed=1).waypoints
    free = np.array(free)
    memo.remember_free(free, p.obstacles)
    assert memo.path_is_free(free, p.obstacles) and counting.edge_calls == 0
    moved = free.copy()
    moved[1] += 0.3
    for path in (moved, np.stack([p.start, p.goal]), free[:1]):
        assert memo.path_is_free(path, p.obstacles) == path_is_free(counting, path, p.obstacles)
    assert counting.edge_calls > 0
    assert not memo.path_is_free(np.stack([p.start, p.goal]), p.obstacles)
