"""``SlicedSearch``: one ``planner.plan`` call run a slice of wall-clock time at a time.

A controller that must answer every control period cannot wait for a long planning call, yet a
hard problem needs more than what is left of one period. ``SlicedSearch`` runs the call in a
worker thread that runs only while the caller waits for it (``run_slice``), so the compute is
the same as a call made in the caller's own thread, cut into pieces: the worker's planning
clock (``planners.base.planning_time``) is its running time, which stops between slices, and
it hands control back at the first check of its clock after the slice's end. The call's
``time_budget`` bounds the running time, summed over the slices; the planners check their clock
between bounded pieces of work, so a slice overruns its end by at most one such piece.

Only planners whose budget is their ``Clock`` can be sliced (``Planner.sliceable``): OMPL's own
C++ timer would not stop between slices.
"""

from __future__ import annotations

import math
import threading
import time

from planners.base import Planner, set_planning_time_source
from planners.errors import PlannerParameterError
from planners.problem import Problem
from planners.result import PlanResult


class SlicedSearch:
    """``planner.plan(problem, time_budget, seed=seed)``, run by ``run_slice`` a slice at a
    time (see the module docstring); ``result`` once ``done``."""

    def __init__(self, planner: Planner, problem: Problem, time_budget: float,
                 seed: int | None = None, max_iterations: int | None = None) -> None:
        if not planner.sliceable:
            raise PlannerParameterError(
                f"planner {planner.name!r} cannot be run in slices (its budget is not its Clock)")
        self.planner, self.problem = planner, problem
        self.time_budget, self.seed, self.max_iterations = time_budget, seed, max_iterations
        self.result: PlanResult | None = None
        self.done = False
        self.running_time = 0.0  # [s] the worker ran, summed over the slices so far
        self._error: BaseException | None = None
        self._cancelled = False
        self._slice_end = 0.0  # time.perf_counter instant at which the worker yields
        self._resumed_at = 0.0
        self._grant = threading.Event()  # set: the worker may run
        self._yielded = threading.Event()  # set: the worker has stopped (paused or finished)
        self._thread: threading.Thread | None = None

    def run_slice(self, duration: float) -> bool:
        """Let the search run for about ``duration`` [s] of wall-clock time (the caller waits
        meanwhile); True once it is done (``result`` set). Errors of the call are raised here."""
        if self.done:
            return True
        self._slice_end = time.perf_counter() + max(0.0, float(duration))
        self._yielded.clear()
        if self._thread is None:
            self._thread = threading.Thread(target=self._work, daemon=True,
                                            name="sliced-search")
            self._thread.start()
        else:
            self._grant.set()
        self._yielded.wait()
        if self._error is not None:
            raise self._error
        return self.done

    def cancel(self) -> None:
        """Stop the search (its clock reads as spent from now on) and wait for the worker; the
        result is dropped."""
        self._cancelled = True
        if self._thread is not None and not self.done:
            self._yielded.clear()
            self._grant.set()
            self._thread.join()
        self.result = None
        self.done = True

    # -- in the worker thread --------------------------------------------------------------
    def _work(self) -> None:
        set_planning_time_source(self._now)
        self._resumed_at = time.perf_counter()
        try:
            self.result = self.planner.plan(self.problem, time_budget=self.time_budget,
                                            max_iterations=self.max_iterations, seed=self.seed)
        except BaseException as exc:  # raised again in the caller's thread
            self._error = exc
        finally:
            self.running_time += time.perf_counter() - self._resumed_at
            self.done = True
            self._yielded.set()

    def _now(self) -> float:
        """The worker's planning clock [s]: its running time; pauses first when the slice is
        over (inf once cancelled: every budget reads as spent)."""
        if self._cancelled:
            return math.inf
        t = time.perf_counter()
        if t >= self._slice_end:
            self.running_time += t - self._resumed_at
            self._grant.clear()
            self._yielded.set()
            self._grant.wait()
            if self._cancelled:
                return math.inf
            self._resumed_at = t = time.perf_counter()
        return self.running_time + (t - self._resumed_at)
