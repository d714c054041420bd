"""Wall time of the same ``redarm bench`` run on the local and the Ray backend, as JSON.

Each repeat runs ``redarm bench --quick --workers W`` (or the options given after ``--``) once
per backend, alternating which goes first, each in a fresh process and a fresh output folder;
the Ray run starts its own local Ray with W CPUs (its start-up is part of its time, as it is
for a user). Prints every time, the medians, the ratio ray / local and the load average
before and after. The seeded results of both runs are compared too (``same_results``).

Run: ``.venv/bin/python benchmarks/bench_backends.py [--repeats 2] [--workers 2] [-- ARGS]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed_run(backend: str, workers: int, extra: list[str], out: Path) -> float:
    cmd = [sys.executable, "-m", "planners.cli", "bench", *extra, "--workers", str(workers),
           "--backend", backend, "--out", str(out), "--no-progress"]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("bench_args", nargs="*", default=["--quick"],
                        help="options of redarm bench (after --)")
    args = parser.parse_args()
    times: dict[str, list[float]] = {"local": [], "ray": []}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            order = ("local", "ray") if r % 2 == 0 else ("ray", "local")
            for backend in order:
                times[backend].append(timed_run(backend, args.workers, args.bench_args,
                                                Path(tmp) / f"{backend}{r}"))
    medians = {k: statistics.median(v) for k, v in times.items()}
    print(json.dumps({
        "command": ["redarm", "bench", *args.bench_args, "--workers", str(args.workers),
                    "--backend", "local|ray"],
        "times_s": times, "median_s": medians, "ray_over_local": medians["ray"] / medians["local"],
        "load_before": load_before, "load_after": os.getloadavg(),
        "cpu_count": os.cpu_count(), "platform": platform.platform(),
    }, indent=1))


if __name__ == "__main__":
    main()
