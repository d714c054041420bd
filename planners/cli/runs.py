"""What ``redarm bench`` and ``redarm eval`` share about long runs: backend options, resuming,
and what to say when a run stops early."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from planners.evaluation.runner import (
    BACKENDS,
    Backend,
    ItemFailedError,
    RunInterrupted,
    WorkerDiedError,
    make_backend,
)


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """``--backend``, ``--address``, ``--workers``, ``--resume``, ``--no-progress``."""
    parser.add_argument("--backend", choices=BACKENDS, default="local",
                        help="local: processes on this machine; ray: a Ray cluster")
    parser.add_argument("--address", default=None,
                        help="Ray cluster address (ray backend; 'auto' = the one `ray start "
                        "--head` started here; default: a new local Ray)")
    parser.add_argument("--workers", type=int,
                        help="parallel processes (default: all cores; for ray without "
                        "--address, the CPUs of the local Ray)")
    parser.add_argument("--resume", action="store_true",
                        help="continue an interrupted run from its journal, skipping "
                        "finished work (same options as the interrupted run)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")


def backend_from_args(args: argparse.Namespace, workers: int) -> Backend:
    """The backend the options name (``BackendError`` for a bad combination)."""
    return make_backend(args.backend, workers, args.address)


def resume_command(args: argparse.Namespace) -> str:
    """The command line that continues this run: the same one with ``--resume``."""
    argv = list(getattr(args, "argv", None) or [])
    if "--resume" not in argv:
        argv.append("--resume")
    return shlex.join(["redarm", *argv])


def report_stop(prog: str, err: BaseException, journal: Path, args: argparse.Namespace) -> int:
    """Say why the run stopped, what is saved and how to resume; returns the exit code
    (128 + signal number after SIGINT / SIGTERM, 1 after a failure)."""
    if isinstance(err, RunInterrupted):
        print(f"\n{prog}: {err}: {err.saved} of {err.total} work items are saved in "
              f"{journal}")
        code = err.exit_code
    else:
        assert isinstance(err, ItemFailedError | WorkerDiedError)
        print(f"\n{prog}: error: {err}; the finished work items are saved in {journal}")
        code = 1
    print(f"resume with: {resume_command(args)}", flush=True)
    return code


STOPS = (RunInterrupted, ItemFailedError, WorkerDiedError)
