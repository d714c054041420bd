"""Running picklable work items on a backend, each result journaled as it completes.

``run_items(items, journal, backend)`` skips the items the journal already holds, runs the
rest on ``backend`` (:class:`LocalBackend`: a process pool on this machine; :class:`RayBackend`:
a Ray cluster) and appends each result to the journal the moment it arrives. It returns the
results in the order of ``items``, whatever order they finished in, so a resumed or a
distributed run assembles exactly what a serial one does.

Faults: a worker that dies (a crash, the OOM killer, SIGKILL) breaks the local pool; the pool
is rebuilt and the unfinished items resubmitted, each item at most ``max_retries`` more times
(Ray retries dead workers itself, as often). SIGINT and SIGTERM to the main process (or
Ctrl-C, SIGINT to the whole process group) raise :class:`RunInterrupted` in the main process
within ``POLL_S``; the workers ignore SIGINT, so only the main process decides, and it stops
them (SIGTERM, then SIGKILL; Ray: cancels its tasks) before the exception leaves
``run_items``. Work items always run in worker processes with one BLAS thread, so their
floating-point results do not depend on the backend or the number of workers.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.forkserver
import os
import signal
import sys
from collections import Counter, deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Protocol

from planners.evaluation.records import Journal

POLL_S = 0.5  # [s] longest wait for a result before the main process looks at signals again


@dataclass(frozen=True)
class WorkItem:
    """``fn(*args)`` under a unique ``key``; ``fn`` a module-level function (picklable) that
    returns a JSON-ready value."""

    key: str
    fn: Callable[..., Any]
    args: tuple = field(default=())


class RunInterrupted(Exception):  # a stop the user asked for, not an error
    """SIGINT or SIGTERM stopped a run; ``saved`` of ``total`` items are in the journal."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        self.saved = 0
        self.total = 0
        super().__init__(f"interrupted by {signal.Signals(signum).name}")

    @property
    def exit_code(self) -> int:
        """The shell's convention: 128 + the signal number (130 SIGINT, 143 SIGTERM)."""
        return 128 + self.signum


class WorkerDiedError(RuntimeError):
    """A work item whose worker process died more often than the retries allow."""


class ItemFailedError(RuntimeError):
    """A work item raised; the items finished before it stay in the journal."""


class Backend(Protocol):
    """Where work items run: ``start()``, ``run(items, on_done, stop)``, ``close()``; ``run``
    calls ``on_done(item, result)`` in the main process as each item finishes and
    ``stop.poll()`` at least every ``POLL_S``."""

    def start(self) -> None: ...

    def run(self, items: Sequence[WorkItem], on_done: Callable[[WorkItem, Any], None],
            stop: SignalStop) -> None: ...

    def close(self) -> None: ...


class SignalStop:
    """While :meth:`installed`, SIGINT and SIGTERM are recorded (the first one) and
    :meth:`poll` raises :class:`RunInterrupted` after one. The handler itself raises nothing,
    so no library call of the main process (Ray's ``wait``, say) is cut in half."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def _handler(self, signum: int, _frame: object) -> None:
        if self.signum is None:
            self.signum = signum

    def poll(self) -> None:
        """Raise :class:`RunInterrupted` if a signal came."""
        if self.signum is not None:
            raise RunInterrupted(self.signum)

    @contextlib.contextmanager
    def installed(self) -> Iterator[SignalStop]:
        previous = {s: signal.signal(s, self._handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for s, h in previous.items():
                signal.signal(s, h)


def _worker_init() -> None:
    """Workers ignore SIGINT (Ctrl-C reaches the whole group; the main process decides) and
    die on SIGTERM (how the main process stops them)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _call(fn: Callable[..., Any], args: tuple) -> Any:
    return fn(*args)


class LocalBackend:
    """``workers`` processes on this machine, forked from a fork server that imported the
    items' modules with one BLAS / OpenMP thread (as Ray runs tasks): the same floating-point
    results as Ray's, and no oversubscribed cores."""

    def __init__(self, workers: int, max_retries: int = 2) -> None:
        if workers < 1 or max_retries < 0:
            raise ValueError(f"workers must be >= 1 and max_retries >= 0, got {workers}, "
                             f"{max_retries}")
        self.workers = workers
        self.max_retries = max_retries

    def start(self) -> None:
        pass

    def close(self) -> None:
        pass

    def run(self, items: Sequence[WorkItem], on_done: Callable[[WorkItem, Any], None],
            stop: SignalStop) -> None:
        todo, attempts = deque(items), Counter[str]()
        while todo:
            lost = self._run_pool(todo, on_done, stop)
            if lost:
                print(f"a worker died; retrying {len(lost)} work item(s) on a new pool",
                      file=sys.stderr, flush=True)
            for item in lost:
                attempts[item.key] += 1
                if attempts[item.key] > self.max_retries:
                    raise WorkerDiedError(
                        f"work item {item.key} lost its worker {attempts[item.key]} times")
            todo.extendleft(reversed(lost))

    def _run_pool(self, todo: deque[WorkItem], on_done: Callable[[WorkItem, Any], None],
                  stop: SignalStop) -> list[WorkItem]:
        """Run ``todo`` on a fresh pool; returns the items in flight when a worker died."""
        modules = {__name__, *(item.fn.__module__ for item in todo)}
        with _single_threaded_env():  # spawned workers start as late as the first submit
            return self._run_on(ProcessPoolExecutor(
                max_workers=self.workers, initializer=_worker_init,
                mp_context=_context(modules)), todo, on_done, stop)

    def _run_on(self, pool: ProcessPoolExecutor, todo: deque[WorkItem],
                on_done: Callable[[WorkItem, Any], None], stop: SignalStop) -> list[WorkItem]:
        running: dict[Any, WorkItem] = {}
        finished = False
        try:
            while todo or running:
                while todo and len(running) < self.workers:  # none queued: all start at once
                    item = todo.popleft()
                    running[pool.submit(_call, item.fn, item.args)] = item
                done, _ = wait(running, timeout=POLL_S, return_when=FIRST_COMPLETED)
                stop.poll()
                for fut in done:
                    item = running.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        return [item, *running.values()]
                    except Exception as err:
                        raise ItemFailedError(f"work item {item.key} failed: {err!r}") from err
                    on_done(item, result)
            finished = True
            return []
        finally:
            _stop_pool(pool, graceful=finished)


SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@contextlib.contextmanager
def _single_threaded_env() -> Iterator[None]:
    """``SINGLE_THREAD`` in ``os.environ`` meanwhile (read by a fork server or spawned
    process when it loads numpy, before any work)."""
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD}
    os.environ.update(SINGLE_THREAD)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _context(modules: set[str]) -> multiprocessing.context.BaseContext:
    """The fork server (started now, with ``modules`` imported), or spawn where there is
    none; never a plain fork of the main process (its BLAS threads are set up already)."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(sorted(m for m in modules if m != "__main__"))
    multiprocessing.forkserver.ensure_running()
    return ctx


def _stop_pool(pool: ProcessPoolExecutor, graceful: bool) -> None:
    """Shut ``pool`` down; unless ``graceful``, stop its workers first (SIGTERM, then SIGKILL
    after 2 s) so that none is left running or hung."""
    if graceful:
        pool.shutdown(wait=True)
        return
    # ProcessPoolExecutor has no public way to stop busy workers: its process table is needed.
    processes = list(getattr(pool, "_processes", {}).values())
    for p in processes:
        with contextlib.suppress(OSError, AttributeError):
            p.terminate()
    for p in processes:
        p.join(timeout=2.0)
        if p.is_alive():
            p.kill()
            p.join(timeout=2.0)
    pool.shutdown(wait=False, cancel_futures=True)


class RayBackend:
    """A Ray cluster at ``address`` (None: start a local Ray with ``workers`` CPUs; "auto":
    the cluster ``ray start --head`` started on this machine)."""

    def __init__(self, address: str | None = None, workers: int | None = None,
                 max_retries: int = 2) -> None:
        self.address = address
        self.workers = workers
        self.max_retries = max_retries
        self._started = False

    def start(self) -> None:
        try:
            import ray
        except ImportError as err:  # the optional `cluster` extra
            raise BackendError("the ray backend needs Ray: pip install 'redarm-gym[cluster]'"
                               ) from err
        if not ray.is_initialized():
            ray.init(address=self.address, include_dashboard=False, log_to_driver=False,
                     num_cpus=self.workers if self.address is None else None,
                     runtime_env={"env_vars": SINGLE_THREAD})
            self._started = True

    def close(self) -> None:
        import ray

        if self._started:
            ray.shutdown()
            self._started = False

    def run(self, items: Sequence[WorkItem], on_done: Callable[[WorkItem, Any], None],
            stop: SignalStop) -> None:
        import ray

        remote = ray.remote(_call).options(max_retries=self.max_retries, retry_exceptions=False)
        window = 2 * max(1, int(ray.cluster_resources().get("CPU", 1)))
        todo, running = deque(items), {}
        try:
            while todo or running:
                while todo and len(running) < window:
                    item = todo.popleft()
                    running[remote.remote(item.fn, item.args)] = item
                ready, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
                stop.poll()
                for ref in ready:
                    item = running.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.WorkerCrashedError as err:
                        raise WorkerDiedError(f"work item {item.key} lost its worker "
                                              f"{self.max_retries + 1} times") from err
                    except ray.exceptions.RayTaskError as err:
                        raise ItemFailedError(f"work item {item.key} failed: {err}") from err
                    on_done(item, result)
        except BaseException:
            for ref in running:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)
            raise


class BackendError(ValueError):
    """An unknown backend name or one whose package is missing."""


BACKENDS: tuple[str, ...] = ("local", "ray")


def make_backend(name: str, workers: int, address: str | None = None) -> Backend:
    """``"local"`` (``workers`` processes) or ``"ray"`` (the cluster at ``address``; a local Ray
    with ``workers`` CPUs if None)."""
    if name == "local":
        if address is not None:
            raise BackendError("--address is for the ray backend only")
        return LocalBackend(workers)
    if name == "ray":
        return RayBackend(address, workers)
    raise BackendError(f"unknown backend {name!r}; choose one of {', '.join(BACKENDS)}")


def run_items(items: Sequence[WorkItem], journal: Journal, backend: Backend,
              desc: str = "work items", progress: bool = True) -> list[Any]:
    """Every item's result in the order of ``items``: the journal's for items it holds, the
    others run on ``backend`` and journaled as they finish (see the module docstring)."""
    from tqdm.auto import tqdm

    keys = [item.key for item in items]
    if len(set(keys)) != len(keys):
        raise ValueError("work item keys must be unique")
    todo = [item for item in items if item.key not in journal.done]
    bar = tqdm(total=len(items), initial=len(items) - len(todo), desc=desc, unit="item",
               disable=not progress)

    def on_done(item: WorkItem, result: Any) -> None:
        journal.append(item.key, result)
        bar.update()

    try:
        if todo:
            backend.start()  # first: ray.init installs signal handlers of its own
            try:
                with SignalStop().installed() as stop:
                    backend.run(todo, on_done, stop)
            finally:
                backend.close()
    except RunInterrupted as stop:
        stop.saved = sum(k in journal.done for k in keys)
        stop.total = len(items)
        raise
    finally:
        bar.close()
    return [journal.done[k] for k in keys]
