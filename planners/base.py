"""``Planner``: the common ``plan`` entry point (argument checks, timing, final verification)."""

from __future__ import annotations

import copy
import math
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from planners.errors import PlannerParameterError
from planners.paths import path_is_free
from planners.problem import Problem
from planners.result import PlanResult, path_cost
from planners.static_world import StaticWorld

_THIS_THREAD = threading.local()


def planning_time() -> float:
    """[s] as the planning clock of this thread reads it: ``time.perf_counter``, or, in a
    thread that ``set_planning_time_source`` gave a source (a search run a slice at a time),
    that source."""
    source = getattr(_THIS_THREAD, "source", None)
    return time.perf_counter() if source is None else source()


def set_planning_time_source(source: Callable[[], float] | None) -> None:
    """Make ``planning_time`` read ``source`` [s] in the calling thread (None: the wall
    clock again)."""
    _THIS_THREAD.source = source


@dataclass
class Clock:
    """Time budget of one ``plan`` call (``planning_time``: wall-clock time, or a sliced
    search's running time) and the best-cost history it records."""

    budget: float
    max_iterations: int | None
    t0: float = field(default_factory=planning_time)
    history: list[tuple[float, float]] = field(default_factory=list)
    costed: tuple[np.ndarray, float] | None = None  # (path, its cost) of ``record_path``

    def elapsed(self) -> float:
        """Seconds since the call started."""
        return planning_time() - self.t0

    def out_of_time(self) -> bool:
        """True once the time budget is spent."""
        return self.elapsed() >= self.budget

    def done(self, iteration: int) -> bool:
        """True when the budget or the iteration limit is exhausted."""
        return self.out_of_time() or (
            self.max_iterations is not None and iteration >= self.max_iterations)

    def record(self, cost: float) -> None:
        """Note a new best cost (only improvements are kept)."""
        if not self.history or cost < self.history[-1][1] - 1e-12:
            self.history.append((self.elapsed(), float(cost)))

    def record_path(self, path: np.ndarray) -> None:
        """``record`` of ``cost_of(path)``, kept for ``cost_of`` this array."""
        cost = self.cost_of(path)
        self.note_cost(path, cost)
        self.record(cost)

    def note_cost(self, path: np.ndarray, cost: float) -> None:
        """Keep ``cost`` as the cost of ``path`` for ``cost_of``: the caller's promise that it
        is ``path_cost(path)``, bit for bit (NaN: not known)."""
        if not math.isnan(cost):
            self.costed = (path, cost)

    def cost_of(self, path: np.ndarray) -> float:
        """``path_cost(path)``: the one kept by ``record_path`` or ``note_cost`` when it was
        given this very array (the planners do not change a path they return)."""
        if self.costed is not None and self.costed[0] is path:
            return self.costed[1]
        return path_cost(path)


def check_unit_interval(name: str, value: float) -> float:
    """``value`` as a float in [0, 1] or a ``PlannerParameterError``."""
    v = float(value)
    if not (0.0 <= v <= 1.0):
        raise PlannerParameterError(f"{name} must be in [0, 1], got {value!r}")
    return v


def check_positive(name: str, value: float, integer: bool = False) -> float:
    """``value`` as a positive finite number (int if ``integer``) or a ``PlannerParameterError``."""
    return _check_number(name, value, integer, allow_zero=False)


def check_non_negative(name: str, value: float, integer: bool = False) -> float:
    """``value`` as a finite number >= 0 (int if ``integer``) or a ``PlannerParameterError``."""
    return _check_number(name, value, integer, allow_zero=True)


def _check_number(name: str, value: float, integer: bool, allow_zero: bool) -> float:
    kind = "non-negative" if allow_zero else "positive"
    v = float(value)
    if integer and (isinstance(value, bool) or not math.isfinite(v) or int(v) != v):
        raise PlannerParameterError(f"{name} must be a {kind} integer, got {value!r}")
    if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
        raise PlannerParameterError(f"{name} must be {kind} and finite, got {value!r}")
    return int(v) if integer else v


class EdgeMemo:
    """A checker proxy that remembers ``edge_in_collision`` answers for one static problem.

    Planners and the final verification ask for the same segments (a path's edges were already
    checked while it was built); the memo returns the checker's own earlier answer for an
    identical segment (same end configurations, same obstacles). Everything else is forwarded.
    (The checker's own ``edge_in_collision`` runs float64 (6,) ends among static obstacles
    compiled, validation included.)
    """

    def __init__(self, checker: object) -> None:
        self._checker = checker
        self._memo: dict[tuple[bytes, bytes, int], bool] = {}
        self._world: tuple[object, StaticWorld | None] | None = None  # (obstacles, its world)
        self._free_path: tuple[tuple[int, ...], bytes, int] | None = None  # ``remember_free``'s
        self._folded = False  # the segments of ``_free_path`` are not in the memo yet

    def __getattr__(self, name: str) -> object:
        return getattr(self._checker, name)

    @property
    def inner(self) -> object:
        """The checker whose answers are remembered."""
        return self._checker

    def static_world(self, obstacles: object) -> StaticWorld | None:
        """``StaticWorld.of(inner, obstacles)``, made once for the last obstacle sequence."""
        if self._world is None or self._world[0] is not obstacles:
            self._world = (obstacles, StaticWorld.of(self._checker, obstacles))
        return self._world[1]

    def remember_free(self, path: np.ndarray, obstacles: object) -> None:
        """Note the segments of ``path`` (K, 6) float64 as free among ``obstacles``: the caller
        proved each with the checker's own edge query (``planners.static_world``). The
        segments enter the memo when it first misses (most calls only ask ``path_is_free``)."""
        if len(path) >= 2:  # (a single waypoint is checked by ``in_collision``)
            self._unfold()
            self._free_path = (path.shape, path.tobytes(), id(obstacles))
            self._folded = True

    def _unfold(self) -> None:
        """Put the segments of the path last noted by ``remember_free`` into the memo (keys of
        its rows' bytes, as ``tobytes`` of each row gives them)."""
        if self._folded:
            self._folded = False
            shape, raw, tag = self._free_path
            row = len(raw) // shape[0]
            for k in range(shape[0] - 1):
                self._memo[(raw[k * row:(k + 1) * row], raw[(k + 1) * row:(k + 2) * row],
                            tag)] = False

    def path_is_free(self, path: np.ndarray, obstacles: object) -> bool:
        """``paths.path_is_free`` by the remembered answers: at once for the path last noted
        by ``remember_free`` (float64 (K, 6), the same values), segment by segment else."""
        if (self._free_path is not None and path.dtype == np.float64
                and self._free_path == (path.shape, path.tobytes(), id(obstacles))):
            return True
        return path_is_free(self, path, obstacles)

    def edge_in_collision(self, q_a: object, q_b: object, obstacles: object = (),
                          times: object = None) -> bool:
        if times is not None:
            return self._checker.edge_in_collision(q_a, q_b, obstacles, times)
        a = np.asarray(q_a, dtype=np.float64)
        b = np.asarray(q_b, dtype=np.float64)
        key = (a.tobytes(), b.tobytes(), id(obstacles))
        hit = self._memo.get(key)
        if hit is None and self._folded:
            self._unfold()
            hit = self._memo.get(key)
        if hit is None:
            hit = self._check(a, b, obstacles)
            self._memo[key] = hit
        return hit

    def edge_free_among(self, obstacles: object) -> Callable[[np.ndarray, np.ndarray], bool]:
        """``lambda a, b: not edge_in_collision(a, b, obstacles)`` for float64 (6,) arrays a, b
        (the caller's promise: they are not converted), remembered in the same memo."""
        memo, tag, check = self._memo, id(obstacles), self._check

        def edge_free(a: np.ndarray, b: np.ndarray) -> bool:
            key = (a.tobytes(), b.tobytes(), tag)
            hit = memo.get(key)
            if hit is None and self._folded:
                self._unfold()
                hit = memo.get(key)
            if hit is None:
                hit = memo[key] = check(a, b, obstacles)
            return not hit

        return edge_free

    def _check(self, a: np.ndarray, b: np.ndarray, obstacles: object) -> bool:
        return bool(self._checker.edge_in_collision(a, b, obstacles))


class EndsInCollision(Exception):
    """Raised by the ``_solve`` of a planner that checks start and goal itself
    (``Planner.checks_ends``) when one of them collides."""


def _with_checker(problem: Problem, checker: object) -> Problem:
    """``problem`` with another checker, not validated again (``replace`` would)."""
    out = copy.copy(problem)
    object.__setattr__(out, "checker", checker)
    return out


def _close(q: np.ndarray, ref: np.ndarray) -> bool:
    """``np.allclose(q, ref)`` (default tolerances) for two finite-or-not (6,) arrays (float64;
    the same values, as planners return their ends, are close without arithmetic)."""
    if q.shape != ref.shape:
        return False
    return q.tobytes() == ref.tobytes() or bool(np.all(np.abs(q - ref)
                                                       <= 1e-8 + 1e-5 * np.abs(ref)))


class Planner(ABC):
    """A joint-space planner. Subclasses implement ``_solve``; ``plan`` is shared.

    The geometric planners plan against the obstacles at ``problem.start_time``
    (``problem.frozen()``); time-aware execution is the scripted policy's job.
    """

    name: str = ""
    sliceable: bool = True  # its budget is its Clock, so a search can run in slices

    def plan(self, problem: Problem, time_budget: float = 1.0,
             max_iterations: int | None = None, seed: int | None = None) -> PlanResult:
        """Plan from ``problem.start`` to ``problem.goal`` within ``time_budget`` [s].

        Every returned waypoint and segment is verified with ``checker.edge_in_collision``;
        a path that fails the check is reported as a failure, never returned as a success.
        """
        if not isinstance(problem, Problem):
            raise PlannerParameterError(f"problem must be a planners.Problem, got {problem!r}")
        budget = check_positive("time_budget", time_budget)
        if max_iterations is not None:
            max_iterations = int(check_positive("max_iterations", max_iterations, integer=True))
        rng = np.random.default_rng(seed)
        static = _with_checker(problem.frozen(), EdgeMemo(problem.checker))
        checker = static.checker
        n0 = checker.n_checks
        clock = Clock(budget, max_iterations)
        world = checker.static_world(static.obstacles)
        if not self.checks_ends(world):
            ends = np.array((static.start, static.goal))
            if (world.any_in_collision(ends) if world is not None
                    else np.any(checker.in_collision(ends, static.obstacles))):
                return self._result(False, None, clock, checker, n0,
                                    "start or goal in collision")
        try:
            path = self._solve(static, clock, rng)
        except EndsInCollision:
            return self._result(False, None, clock, checker, n0, "start or goal in collision")
        if path is None:
            return self._result(False, None, clock, checker, n0, "no path within the budget")
        if not (isinstance(path, np.ndarray) and path.dtype == np.float64):
            path = np.asarray(path, dtype=np.float64)  # (of a float64 array: a new view)
        ok = (path.ndim == 2 and len(path) > 0 and _close(path[0], static.start)
              and _close(path[-1], static.goal) and checker.path_is_free(path, static.obstacles))
        if not ok:
            return self._result(False, None, clock, checker, n0, "path failed verification")
        return self._result(True, path, clock, checker, n0, "")

    def _result(self, success: bool, path: np.ndarray | None, clock: Clock, checker: object,
                n0: int, message: str) -> PlanResult:
        t = clock.elapsed()
        if path is None:
            return PlanResult(False, np.zeros((0, 6)), math.inf, tuple(clock.history), t,
                              int(checker.n_checks - n0), self.name, message)
        cost = clock.cost_of(path)
        history = list(clock.history)
        if not history or abs(history[-1][1] - cost) > 1e-9:
            history.append((t, cost))
        path.setflags(write=False)
        return PlanResult(True, path, cost, tuple(history), t, int(checker.n_checks - n0),
                          self.name, message)

    def checks_ends(self, world: StaticWorld | None) -> bool:
        """True when ``_solve`` checks start and goal itself (raising ``EndsInCollision``,
        before anything else is evaluated) among the static obstacles of ``world``, so that
        ``plan`` does not."""
        return False

    @abstractmethod
    def _solve(self, problem: Problem, clock: Clock, rng: np.random.Generator
               ) -> np.ndarray | None:
        """A candidate (K, 6) path from start to goal, or None if none was found in time."""
