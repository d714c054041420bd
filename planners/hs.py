"""``hs``: the project's improved harmony search planner (harmony search at its core).

What it adds to the paper's greedy step-wise search (each earns its place in
``benchmarks/bench_planners.py``):

1. Direct edge first: if the straight joint-space motion start -> goal is free, it is optimal.
2. Whole-path harmonies: a harmony is K via points (K x 6 numbers) of the path
   start -> v_1 .. v_K -> goal, so the search is global instead of greedy.
3. Clearance-aware objective: f = path_cost + penalty * sum_s w_s max(0, margin - clearance(s))
   over points s sampled along the path (``checker.clearance``; each segment evenly, as densely
   as its tool sweep needs, w_s = 1 / its sample count), a smooth measure of how far a
   harmony is from feasibility instead of a flat "collides" flag.
4. IHS dynamic parameters (Mahdavi et al. 2007): PAR grows linearly and bw shrinks
   exponentially over each run; global-best pitch adjustment (Omran & Mahdavi 2008).
5. Restarts with more via points (K = 1, 2, 3, ...) when the search stalls.
6. Shortcutting of the verified path (greedy vertex skipping + random shortcuts).

Work per plan: harmonies are scored in batches (one ``clearance`` call per batch), and the
initial memory only as far as needed: since f >= path cost, harmonies are scored in order of
path cost until the best feasible one is known, which is verified (``edge_in_collision`` of
its segments) and, when the search ends there, the rest is never scored; the same harmony is
found as by scoring them all. Edge answers are remembered for the call (``base.EdgeMemo``).
With a plain ``CollisionChecker`` (``static_world.StaticWorld``) these loops, the path checks
and the shortcutting run compiled (``hs_kernels``) with the same values and verdicts, so the
same seed and budget give the same path; any other checker takes the Python path. The common
plan (its ends, the direct edge, the first run up to its first verified path, the shortcutting)
is then one compiled call (``hs_kernels.first_plan``); the search goes on in Python from there
when that run finds nothing.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator

import numpy as np

from planners import hs_kernels
from planners.base import (
    Clock,
    EdgeMemo,
    EndsInCollision,
    Planner,
    check_non_negative,
    check_positive,
    check_unit_interval,
)
from planners.harmony import HarmonyMemory
from planners.paths import SWEEP_WEIGHTS, path_is_free, shortcut
from planners.problem import Problem
from planners.result import COST_WEIGHTS
from planners.static_world import StaticWorld
from redarm_gym.collision import CollisionChecker, Sphere
from redarm_gym.robot import RedArm


class ImprovedHarmonySearch(Planner):
    """Harmony search over via-point paths with a clearance-aware objective (see module doc)."""

    name = "hs"

    def __init__(self, hms: int = 16, hmcr: float = 0.9, par_min: float = 0.3,
                 par_max: float = 0.9, bw_max: float = 0.15, bw_min: float = 0.005,
                 global_best: float = 0.3, batch: int = 8, iterations_per_run: int = 60,
                 stall: int = 15, max_via: int = 3, penalty: float = 50.0,
                 margin: float = 0.05, resolution: float = 1.0, polish: int = 0,
                 shortcuts: int = 8, direct_edge: bool = True, shortcut: bool = True,
                 clearance_objective: bool = True) -> None:
        """Parameters (defaults tuned on seeded env scenarios, see the benchmark):

        hms, hmcr: memory size and memory-considering rate; par_min..par_max and
        bw_max..bw_min [x joint range]: IHS schedules over ``iterations_per_run`` iterations
        of ``batch`` new harmonies each; global_best: probability of taking a component from
        the best harmony; stall: iterations without improvement before a restart with one more
        via point (up to ``max_via``); penalty [1/m] and margin [m]: clearance penalty
        weight and the clearance below which it starts; resolution [m]: largest tool sweep
        bound between the objective's samples of a segment (each segment is sampled by its
        own sweep); polish: extra iterations after the first verified path; shortcuts:
        random shortcut attempts; direct_edge, shortcut, clearance_objective: switch the
        corresponding improvement off for ablations (the latter falls back to the share of
        colliding samples, the paper's flat constraint).
        """
        self.hms = int(check_positive("hms", hms, integer=True))
        self.hmcr = check_unit_interval("hmcr", hmcr)
        self.par_min = check_unit_interval("par_min", par_min)
        self.par_max = check_unit_interval("par_max", par_max)
        self.bw_max = check_positive("bw_max", bw_max)
        self.bw_min = check_positive("bw_min", bw_min)
        self.global_best = check_unit_interval("global_best", global_best)
        self.batch = int(check_positive("batch", batch, integer=True))
        self.iterations_per_run = int(check_positive("iterations_per_run", iterations_per_run,
                                                     integer=True))
        self.stall = int(check_positive("stall", stall, integer=True))
        self.max_via = int(check_positive("max_via", max_via, integer=True))
        self.penalty = check_positive("penalty", penalty)
        self.margin = check_non_negative("margin", margin)
        self.resolution = check_positive("resolution", resolution)
        self.polish = int(check_non_negative("polish", polish, integer=True))
        self.shortcuts = int(check_non_negative("shortcuts", shortcuts, integer=True))
        self.direct_edge = bool(direct_edge)
        self.do_shortcut = bool(shortcut)
        self.clearance_objective = bool(clearance_objective)
        _load_kernels()

    # -- search ----------------------------------------------------------------------------
    def checks_ends(self, world: StaticWorld | None) -> bool:
        """True with a world and ``polish=0``: ``_solve`` checks the ends itself, in the
        compiled call of its common plan."""
        return world is not None and self.polish == 0

    def _solve(self, problem: Problem, clock: Clock, rng: np.random.Generator
               ) -> np.ndarray | None:
        checker, obstacles = problem.checker, problem.obstacles
        memo = checker if isinstance(checker, EdgeMemo) else None
        if memo is not None:  # float64 (6,) rows only, as hs makes them
            edge_free = memo.edge_free_among(obstacles)
            world = memo.static_world(obstacles)
        else:
            def edge_free(a: np.ndarray, b: np.ndarray) -> bool:
                return not checker.edge_in_collision(a, b, obstacles)
            world = StaticWorld.of(checker, obstacles)

        def path_free(path: np.ndarray) -> bool:
            if world is None:
                return all(edge_free(a, b) for a, b in itertools.pairwise(path))
            return world.first_blocked(path, None, edge_free) < 0

        kind, first = "none", None  # the common plan in one compiled call, where it applies
        if self.checks_ends(world):
            if clock.done(0):
                if world.any_in_collision(np.array((problem.start, problem.goal))):
                    raise EndsInCollision
            else:
                kind, first = self._first_plan(problem, clock, rng, world, edge_free)
            if kind == "path":
                if memo is not None:  # for the verification of ``plan``
                    memo.remember_free(first, obstacles)
                clock.record_path(first)
                return first
        if kind == "direct" or (kind == "none" and self.direct_edge and path_free(
                np.array((problem.start, problem.goal)))):
            path = np.array((problem.start, problem.goal))
            if memo is not None and world is not None:  # proven: for the verification of
                memo.remember_free(path, obstacles)  # ``plan`` (the memo has it otherwise)
            return path
        iteration = 0
        run = 0
        # the first run goes on from ``_first_plan``'s memory ("run"), or takes its draws
        resume, drawn = (first, None) if kind == "run" else (None, first)
        while not clock.done(iteration):  # restarts with more via points until one run succeeds
            n_via = 1 + run % self.max_via
            run += 1
            found, iteration, bounds = self._run(problem, clock, rng, n_via, iteration,
                                                 path_free, world, resume, drawn)
            resume = drawn = None
            if found is not None:
                path = found
                if self.do_shortcut:
                    path = self._shortened(found, problem, clock, rng, edge_free, world,
                                           bounds)
                if memo is not None and world is not None:  # for the verification of ``plan``
                    memo.remember_free(path, obstacles)
                clock.record_path(path)  # the cost of the path that is returned
                return path
        return None

    def _first_plan(self, problem: Problem, clock: Clock, rng: np.random.Generator,
                    world: StaticWorld, edge_free: Callable[[np.ndarray, np.ndarray], bool]
                    ) -> tuple[str, object]:
        """The common plan in one compiled call (``hs_kernels.first_plan``): the direct edge,
        the first run (one via point, ``polish=0``) up to its first verified path, and its
        shortcutting, with the draws, values and samples of the steps one by one.

        The ends are checked first (``EndsInCollision``: ``checks_ends``). Returns ("direct",
        None): the direct edge is free; ("path", path): the plan;
        ("run", (memory, its _Batch)): the first run found no path, ``_run`` goes on from
        there; ("none", (normal, uniform)): the kernel does not apply (only the ends evaluated),
        the first run is to take these draws of its memory (``_run``'s ``drawn``). ``rng`` is
        left as after drawing the memory (the shortcutting's draws taken back) where the
        search goes on."""
        n_line = self.hms // 2
        normal = rng.normal(0.0, 0.25, (n_line, 6))
        n_draws = self.shortcuts if self.do_shortcut else 0
        # rng.uniform(lower, upper, (H2, 6)) is lower + (upper - lower) * rng.random((H2, 6)),
        # and the shortcutting's rng.random((n_draws, 4)) follow: one call, the same numbers
        uniform = rng.random(6 * (self.hms - n_line) + 4 * n_draws)
        outcome, path, k, evaluated, cost, extra = hs_kernels.first_plan(
            problem.start, problem.goal, problem.lower, problem.upper, normal, uniform, n_draws,
            self.direct_edge, self.do_shortcut, COST_WEIGHTS, SWEEP_WEIGHTS, self.resolution,
            self.penalty, self.margin, self.clearance_objective, _CHUNK, world.edge)
        world.count(evaluated)
        if outcome == hs_kernels.PLAN_ENDS_BLOCKED:
            raise EndsInCollision
        if outcome == hs_kernels.PLAN_FOUND:
            clock.note_cost(path, cost)
            return "path", path
        if outcome == hs_kernels.PLAN_DIRECT:
            return "direct", None
        if n_draws:  # one 64-bit draw per number: rng as after the memory's draws
            rng.bit_generator.advance(-4 * n_draws)
        if outcome == hs_kernels.PLAN_FALLBACK:
            return "none", (normal, uniform[:6 * (self.hms - n_line)])
        if outcome == hs_kernels.PLAN_NONE:  # extra: the memory, f, free, scored
            n = self.hms
            init = extra[:6 * n].reshape(n, 6)
            batch = _Batch(self, problem, init, 1, world)
            batch.f = extra[6 * n:7 * n].copy()
            batch.free, batch._scored = extra[7 * n:8 * n] > 0.5, extra[8 * n:] > 0.5
            return "run", (init, batch)
        if outcome == hs_kernels.PLAN_SHORTCUT_BEYOND:  # path: the run's verified path
            return "path", self._shortened_by_checker(path, problem, clock, rng, edge_free)
        # PLAN_VERIFY_BEYOND: ``world.first_blocked`` from segment k on; extra: the run's
        # verified path, which segments of ``path`` are proven
        n_found = len(extra) - (len(path) - 1)
        found, proven = extra[:n_found].reshape(-1, 6), extra[n_found:] > 0.5
        free_path = edge_free(path[k], path[k + 1]) and world.first_blocked(
            path, proven, edge_free, first=k + 1) < 0
        return "path", path if free_path else found

    def _shortened(self, found: np.ndarray, problem: Problem, clock: Clock,
                   rng: np.random.Generator, edge_free: Callable[[np.ndarray, np.ndarray], bool],
                   world: StaticWorld | None, bounds: np.ndarray | None = None
                   ) -> np.ndarray:
        """``paths.shortcut`` of the verified path ``found``, compiled when ``world`` is given
        (then not interrupted by the budget: its work is bounded), verified; ``found`` itself
        when the shortened path fails the check (a piece kept from a free segment may be one
        the conservative checker cannot prove). ``bounds``: the clearance bounds of the checks
        that proved the segments of ``found`` (``hs_kernels.first_verified``), if known."""
        if world is not None:
            state = rng.bit_generator.state
            draws = rng.random((self.shortcuts, 4))
            if bounds is None:
                bounds = np.full(len(found) - 1, -np.inf)
            path, proven, status, samples = hs_kernels.shortcut_kernel(
                found, draws, self.direct_edge, world.edge, bounds)
            world.count(samples)
            if status != hs_kernels.EDGE_BEYOND_LIMITS:
                return path if world.first_blocked(path, proven, edge_free) < 0 else found
            rng.bit_generator.state = state  # the same draws for the checker's own path
        return self._shortened_by_checker(found, problem, clock, rng, edge_free)

    def _shortened_by_checker(self, found: np.ndarray, problem: Problem, clock: Clock,
                              rng: np.random.Generator,
                              edge_free: Callable[[np.ndarray, np.ndarray], bool]
                              ) -> np.ndarray:
        """``paths.shortcut`` of ``found`` by the checker's own edge checks (interrupted by
        ``clock``'s budget), verified; ``found`` when that fails."""
        path = shortcut(found, edge_free, rng, self.shortcuts, clock.out_of_time)
        # (The edge answers are remembered: the final verification of ``plan`` asks the same.)
        return path if path_is_free(problem.checker, path, problem.obstacles) else found

    def _run(self, problem: Problem, clock: Clock, rng: np.random.Generator, n_via: int,
             iteration: int, path_free: Callable[[np.ndarray], bool],
             world: StaticWorld | None, first: tuple[np.ndarray, _Batch] | None = None,
             drawn: tuple[np.ndarray, np.ndarray] | None = None
             ) -> tuple[np.ndarray | None, int, np.ndarray | None]:
        """One HS run with ``n_via`` via points; the verified path of its best feasible harmony,
        the iterations so far and the clearance bounds of that path's checks (None: not known).

        The initial memory is scored lazily: its best feasible harmonies are found (and verified)
        by scoring harmonies in order of path cost, a lower bound of the objective, and the rest
        is scored only when the search goes on past the first iteration. The result is the same
        as scoring them all first. ``first``: (memory, _Batch) of a start that found no
        verified path (``_first_plan``), to go on from; ``drawn``: (normal (H1, 6 K), u (H2 6 K,))
        already drawn for the memory (``_first_plan``'s, ``rng`` as after them), the numbers its
        ``rng.normal`` and ``rng.uniform`` (low + (high - low) u) would give.
        """
        dim = 6 * n_via
        low = np.tile(problem.lower, n_via)
        high = np.tile(problem.upper, n_via)
        span = high - low
        memory = HarmonyMemory(self.hms, dim)
        if first is not None:
            init, batch = first
            verified, verified_cost, bounds = None, np.inf, None
        else:
            # Initial memory: via points scattered around the straight line and uniformly.
            frac = (np.arange(1, n_via + 1) / (n_via + 1))[:, None]
            line = (problem.start + frac * (problem.goal - problem.start)).ravel()
            n_line = self.hms // 2
            if drawn is None:
                normal = rng.normal(0.0, 0.25, (n_line, dim))
                uniform = rng.uniform(low, high, (self.hms - n_line, dim))
            else:
                normal, u = drawn
                uniform = low + (high - low) * u.reshape(self.hms - n_line, dim)
            init = np.vstack([line + normal * span, uniform])
            init = np.clip(init, low, high)
            batch = _Batch(self, problem, init, n_via, world)
            verified, verified_cost, bounds = batch.first_verified(path_free)
        polish_left = None if verified is None else self.polish
        if polish_left == 0:
            return verified, iteration, bounds
        f, _ = batch.objective(np.arange(self.hms))
        memory.consider_many(init, f)
        best_seen = memory.best_fitness
        stalled = 0
        candidates: list[tuple[float, np.ndarray]] = []
        for k in range(self.iterations_per_run):
            # Verify the feasible candidates found so far, best first.
            for fx, path in sorted(candidates, key=lambda c: c[0]):
                if fx >= verified_cost:
                    break
                if path_free(path):
                    verified, verified_cost, bounds = path, fx, None
                    if polish_left is None:
                        polish_left = self.polish
                    break
            candidates = []
            if polish_left is not None:
                if polish_left <= 0:
                    break
                polish_left -= 1
            if clock.done(iteration):
                break
            iteration += 1
            t = k / max(1, self.iterations_per_run - 1)
            par = self.par_min + (self.par_max - self.par_min) * t
            bw = self.bw_max * np.exp(np.log(self.bw_min / self.bw_max) * t) * span
            new = memory.improvise(rng, low, high, self.hmcr, par, bw, self.batch,
                                   self.global_best)
            scored = _Batch(self, problem, new, n_via, world)
            f, free = scored.objective(np.arange(len(new)))
            memory.consider_many(new, f)
            candidates = [(float(f[i]), scored.paths[i].copy()) for i in np.flatnonzero(free)]
            if memory.best_fitness < best_seen - 1e-9:
                best_seen, stalled = memory.best_fitness, 0
            else:
                stalled += 1
                if stalled >= self.stall and verified is None:
                    break
        return verified, iteration, bounds


_CHUNK = 4  # harmonies of a new memory scored at a time
_LOADED = False


def _load_kernels() -> None:
    """Load (or compile) ``hs_kernels`` once per process, by planning a small blocked slew:
    so that the first ``plan`` call's budget is not spent loading machine code."""
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    arm = RedArm()
    start, goal = arm.q_home.copy(), arm.q_home.copy()
    start[0], goal[0] = -0.5, 0.5
    ball = Sphere(center=arm.fk(0.5 * (start + goal))[:3, 3], radius=0.5)
    problem = Problem(arm.lower, arm.upper, start, goal, CollisionChecker(arm), (ball,))
    # polish=1: one iteration after the first verified path, so every kernel is called; then
    # the one-call common plan (polish=0)
    ImprovedHarmonySearch(polish=1).plan(problem, time_budget=60.0, max_iterations=100, seed=0)
    ImprovedHarmonySearch().plan(problem, time_budget=60.0, max_iterations=100, seed=0)


class _Batch:
    """Harmonies (n, 6 K) as paths start -> v_1 .. v_K -> goal (``paths`` (n, K + 2, 6)).

    Path costs and the objective's sample counts ``m`` (n, K + 1) (per segment, from its tool
    sweep) are computed at once; the clearance objective of any subset of harmonies with one
    checker call, and each harmony is scored at most once.
    """

    def __init__(self, planner: ImprovedHarmonySearch, problem: Problem,
                 harmonies: np.ndarray, n_via: int, world: StaticWorld | None = None) -> None:
        n = len(harmonies)
        if world is not None:  # the same arrays, compiled
            self.paths, self._seg, self.cost, self.m = hs_kernels.batch_kernel(
                problem.start, problem.goal, harmonies, n_via, COST_WEIGHTS, SWEEP_WEIGHTS,
                planner.resolution)
        else:
            paths = np.empty((n, n_via + 2, 6))
            paths[:, 0] = problem.start
            paths[:, 1:-1] = harmonies.reshape(n, n_via, 6)
            paths[:, -1] = problem.goal
            seg = paths[:, 1:] - paths[:, :-1]  # (n, K + 1, 6)
            self.paths, self._seg = paths, seg
            w = seg * COST_WEIGHTS
            self.cost = np.add.reduce(np.sqrt(np.add.reduce(w * w, axis=2)), axis=1)
            sweep = np.add.reduce(np.abs(seg) * SWEEP_WEIGHTS, axis=2)  # tool sweep bound [m]
            # samples of each segment (n, K + 1): at most ``resolution`` of tool sweep apart
            self.m = np.clip(np.ceil(sweep / planner.resolution), 2, 64).astype(np.int64)
        self._planner, self._problem, self._world = planner, problem, world
        self.f = np.full(n, np.nan)
        self.free = np.zeros(n, dtype=bool)
        self._scored = np.zeros(n, dtype=bool)

    def objective(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objective f and "all samples free" flag of the harmonies ``idx`` (scored once)."""
        todo = idx[~self._scored[idx]]
        if todo.size:
            self._score(todo)
        return self.f[idx], self.free[idx]

    def _score(self, idx: np.ndarray) -> None:
        planner, problem, world = self._planner, self._problem, self._world
        if world is not None:  # the same values, compiled
            world.count(hs_kernels.score_kernel(
                self.paths, self._seg, self.m, idx, self.cost, planner.penalty, planner.margin,
                planner.clearance_objective, world.query, self.f, self.free))
            self._scored[idx] = True
            return
        n, n_seg = len(idx), self.m.shape[1]
        m = self.m[idx]  # (n, K + 1)
        per_seg = m.ravel()
        seg_of = np.repeat(np.arange(n * n_seg), per_seg)  # the segment of each sample
        first = np.cumsum(per_seg) - per_seg  # its first sample
        m_of = per_seg[seg_of]
        s = (np.arange(len(seg_of)) - first[seg_of] + 0.5) / m_of  # interior, evenly spaced
        pts = (self.paths[idx, :-1].reshape(-1, 6)[seg_of]
               + s[:, None] * self._seg[idx].reshape(-1, 6)[seg_of])
        via = self.paths[idx, 1:-1].reshape(-1, 6)
        clear = problem.checker.clearance(np.concatenate([pts, via]), problem.obstacles)
        c_seg, c_via = clear[:len(seg_of)], clear[len(seg_of):].reshape(n, n_seg - 1)
        owner = seg_of // n_seg  # the harmony of each sample (0 .. n - 1)
        hit_seg = np.bincount(owner, weights=c_seg <= 0.0, minlength=n)
        hit_via = np.add.reduce(c_via <= 0.0, axis=1)
        if planner.clearance_objective:
            # each segment's mean violation; a via point counts as a sample of the segment
            # before it
            violation = (np.bincount(owner, np.maximum(0.0, planner.margin - c_seg) / m_of,
                                     minlength=n)
                         + np.add.reduce(np.maximum(0.0, planner.margin - c_via) / m[:, :-1],
                                         axis=1))
        else:
            violation = (hit_seg + hit_via) / (np.add.reduce(m, axis=1) + n_seg - 1)
        self.f[idx] = self.cost[idx] + planner.penalty * violation
        self.free[idx] = (hit_seg == 0) & (hit_via == 0)
        self._scored[idx] = True

    def first_verified(self, path_free: Callable[[np.ndarray], bool]
                       ) -> tuple[np.ndarray | None, float, np.ndarray | None]:
        """The path of the first harmony of ``feasible_best_first`` that passes ``path_free``,
        its f and the clearance bounds of its segments' checks (None: not known), or
        (None, inf, None); compiled with a world (``hs_kernels.first_verified``, which decides
        the segments inside the joint limits itself)."""
        world = self._world
        if world is not None:
            planner = self._planner
            x, status, evaluated, bounds = hs_kernels.first_verified(
                self.paths, self._seg, self.m, self.cost, planner.penalty, planner.margin,
                planner.clearance_objective, _CHUNK, world.query, world.edge, self.f,
                self.free, self._scored)
            world.count(evaluated)
            if status != hs_kernels.EDGE_BEYOND_LIMITS:
                if x < 0:
                    return None, np.inf, None
                return self.paths[x].copy(), float(self.f[x]), bounds
            # a segment left the limits: the generator below, from the start
        for fx, x in self.feasible_best_first():
            path = self.paths[x].copy()
            if path_free(path):
                return path, fx, None
        return None, np.inf, None

    def feasible_best_first(self, chunk: int = _CHUNK) -> Iterator[tuple[float, int]]:
        """(f, index) of the feasible harmonies in increasing f (ties: lower index first), as
        ``sorted`` of all of them would give; harmonies are scored in increasing path cost,
        ``chunk`` at a time, only until the next one is known (f >= path cost)."""
        order = np.argsort(self.cost, kind="stable")
        n = len(order)
        done = 0
        left = np.ones(n, dtype=bool)  # not yielded yet
        while True:
            pool = np.flatnonzero(self._scored & self.free & left)
            if pool.size:
                best = int(pool[np.argmin(self.f[pool])])  # argmin: first of equal values
                bound = self.cost[order[done]] if done < n else np.inf
                if self.f[best] < bound:
                    left[best] = False
                    yield float(self.f[best]), best
                    continue
            if done >= n:
                return
            self.objective(order[done:done + chunk])
            done = min(n, done + chunk)
