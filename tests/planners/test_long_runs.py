"""Long runs: journaled work items, --resume, signals, a killed worker, Ray, OMPL logs.

The compared runs are deterministic: static runs stop at an iteration limit (RRT* and PSO, no
OMPL) and the episodes are ``hs`` on ``Reach-v0`` (no obstacles: the direct edge, planned in
the same few checks however long it may take). Only wall-clock fields are left out of the
comparisons.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planners.evaluation.records import Journal, JournalError
from planners.evaluation.runner import LocalBackend, WorkItem, run_items

ROOT = Path(__file__).resolve().parents[2]
BENCH = ["bench", "--scenarios", "4", "--planners", "rrtstar,pso", "--max-iterations", "1000",
         "--budgets", "0.1,600", "--tiers", "redarm_gym/Reach-v0", "--policies", "hs",
         "--modes", "paused", "--episodes", "2", "--workers", "2", "--no-progress"]
EVAL = ["eval", "--env", "redarm_gym/Reach-v0", "--policy", "hs", "--policy", "pso",
        "--episodes", "3", "--seed", "1000000", "--workers", "2", "--no-progress"]
WALL_CLOCK = ("planning_time", "first_solution_time", "wall_time", "step_times_ms",
              "mean_wall_time", "step_time_ms")
STOP_S = 15.0  # [s] the longest a signalled run may take to exit (under a loaded machine)


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}


def _start(args: list[str]) -> subprocess.Popen:
    """``redarm ARGS`` in its own process group (so that SIGINT can go to the whole group)."""
    return subprocess.Popen([sys.executable, "-m", "planners.cli", *args], env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def _redarm(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "planners.cli", *args], env=_env(),
                          capture_output=True, text=True, timeout=600)


def _items(journal: Path) -> int:
    return max(0, len(journal.read_text().splitlines()) - 1) if journal.exists() else 0


def _seeded(obj: object) -> object:
    """``obj`` without its wall-clock fields (cost histories keep their costs only)."""
    if isinstance(obj, dict):
        return {k: ([c for _, c in v] if k == "cost_history" else _seeded(v))
                for k, v in obj.items() if k not in WALL_CLOCK}
    if isinstance(obj, list):
        return [_seeded(v) for v in obj]
    return obj


def _bench_seeded(out: Path) -> dict:
    r = json.loads((out / "results.json").read_text())
    return _seeded({k: r[k] for k in ("scenario_seeds", "runs", "episodes")}
                   | {"matrix": r["dynamic_matrix"],
                      "config": {k: v for k, v in r["config"].items() if k != "workers"}})


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted local run of ``BENCH`` with OMPL logs."""
    out = tmp_path_factory.mktemp("reference")
    done = _redarm([*BENCH, "--out", str(out), "--ompl-log", str(out / "ompl")])
    assert done.returncode == 0, done.stdout + done.stderr
    return out


def test_journal_refuses_another_configuration_and_skips_a_torn_line(tmp_path) -> None:
    path = tmp_path / "j.jsonl"
    j = Journal(path, {"seed": 1, "n": 2})
    j.append("a", {"x": math.inf})
    j.append("b", [1, 2])
    with path.open("a") as f:
        f.write('{"key": "c", "res')  # a crash mid-line
    resumed = Journal(path, {"seed": 1, "n": 2}, resume=True)
    assert resumed.done == {"a": {"x": None}, "b": [1, 2]}
    resumed.append("c", 3)
    assert Journal(path, {"seed": 1, "n": 2}, resume=True).done["c"] == 3
    with pytest.raises(JournalError, match=r"another configuration.*seed"):
        Journal(path, {"seed": 2, "n": 2}, resume=True)
    with pytest.raises(JournalError, match="does not exist"):
        Journal(tmp_path / "none.jsonl", {}, resume=True)


class _Recording:
    """A backend that runs items in this process and remembers which."""

    def __init__(self) -> None:
        self.ran: list[str] = []
        self.inner = LocalBackend(1)

    def start(self) -> None: ...

    def close(self) -> None: ...

    def run(self, items, on_done, stop) -> None:
        self.ran += [i.key for i in items]
        self.inner.run(items, on_done, stop)


def test_run_items_keeps_item_order_and_skips_journaled_items(tmp_path) -> None:
    items = [WorkItem(f"f{n}", math.factorial, (n,)) for n in range(12)]
    path = tmp_path / "j.jsonl"
    assert run_items(items, Journal(path, {}), LocalBackend(2), progress=False) == [
        math.factorial(n) for n in range(12)]
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:4]) + "\n")  # header + 3 finished items
    backend = _Recording()
    assert run_items(items, Journal(path, {}, resume=True), backend, progress=False) == [
        math.factorial(n) for n in range(12)]
    finished = {json.loads(line)["key"] for line in lines[1:4]}
    assert sorted(backend.ran) == sorted({i.key for i in items} - finished)


def _children(pid: int) -> list[int]:
    try:
        return [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except FileNotFoundError:
        return []


def _descendants(pid: int) -> list[int]:
    return [d for c in _children(pid) for d in (c, *_descendants(c))]


def _running(pid: int) -> bool:
    """``pid`` exists and is no zombie (an exited orphan waiting for init to reap it)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _workers(pid: int) -> list[int]:
    """The pool's workers: the children of the run's fork server."""
    servers = [c for c in _children(pid)
               if b"forkserver" in Path(f"/proc/{c}/cmdline").read_bytes()]
    return [w for s in servers for w in _children(s)]


def _interrupt(out: Path, resume: bool, action: str) -> tuple[subprocess.Popen, str]:
    """Start ``BENCH`` into ``out``, wait for one more finished item, then ``action``."""
    journal = out / "journal.jsonl"
    before = _items(journal) if resume else 0
    proc = _start([*BENCH, "--out", str(out), *(["--resume"] if resume else [])])
    while _items(journal) < before + 1 and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    workers, processes = _workers(proc.pid), _descendants(proc.pid)
    assert len(workers) == 2
    if action == "sigint-group":
        os.killpg(proc.pid, signal.SIGINT)
    elif action == "sigint":
        os.kill(proc.pid, signal.SIGINT)
    elif action == "sigterm":
        os.kill(proc.pid, signal.SIGTERM)
    else:
        os.kill(workers[0], signal.SIGKILL)
    t0 = time.monotonic()
    stdout, _ = proc.communicate(timeout=600)
    if action != "sigkill-worker":
        assert time.monotonic() - t0 < STOP_S, stdout
        deadline = time.monotonic() + 5.0  # the fork server exits when it sees the main gone
        while [p for p in processes if _running(p)] and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [p for p in processes if _running(p)], "processes left behind"
    return proc, stdout


@pytest.mark.slow
def test_interrupted_and_resumed_bench_equals_an_uninterrupted_one(tmp_path, reference
                                                                   ) -> None:
    out = tmp_path / "bench"
    for k, (action, code) in enumerate([("sigint-group", 130), ("sigint", 130),
                                        ("sigterm", 143)]):
        proc, stdout = _interrupt(out, resume=k > 0, action=action)
        assert proc.returncode == code, stdout
        saved = _items(out / "journal.jsonl")
        signame = "SIGTERM" if action == "sigterm" else "SIGINT"
        assert f"interrupted by {signame}: {saved} of 10 work items are saved" in stdout
        assert "resume with: redarm bench --scenarios 4" in stdout
        assert stdout.rstrip().endswith("--resume")
    proc, stdout = _interrupt(out, resume=True, action="sigkill-worker")
    assert proc.returncode == 0, stdout
    assert "a worker died; retrying" in stdout
    assert _bench_seeded(out) == _bench_seeded(reference)


def test_resume_with_other_options_is_refused(tmp_path, reference) -> None:
    out = tmp_path / "bench"
    shutil.copytree(reference, out)
    done = _redarm([*BENCH, "--out", str(out), "--resume", "--episodes", "3"])
    assert done.returncode == 2
    assert "another configuration (differs in n_episodes)" in done.stdout


def test_ompl_logs_load_into_a_planner_arena_database(tmp_path, reference) -> None:
    script = Path(sys.executable).with_name("ompl_benchmark_statistics")
    if not script.exists():
        pytest.skip("ompl_benchmark_statistics (the ompl wheel) is not installed")
    logs = sorted((reference / "ompl").glob("*.log"))
    assert [p.name for p in logs] == ["dynamic_Reach-v0_paused.log", "static.log"]
    db = tmp_path / "bench.db"
    done = subprocess.run([sys.executable, str(script), "-d", str(db), *map(str, logs)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    results = json.loads((reference / "results.json").read_text())
    with sqlite3.connect(db) as conn:
        rows = conn.execute(
            "SELECT plannerConfigs.name, experiments.name, solved, length, collision_checks, "
            "scenario_seed, episode_seed, execution_collision FROM runs "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "JOIN experiments ON runs.experimentid = experiments.id").fetchall()
        progress = conn.execute("SELECT COUNT(*) FROM progress").fetchone()[0]
    static = {(r[0], r[5]): r for r in rows if r[1] == "redarm_static"}
    assert len(static) == len(results["runs"]) == 8
    for run in results["runs"]:
        _, _, solved, length, checks, *_ = static[(run["planner"], run["scenario_seed"])]
        assert (bool(solved), checks) == (run["success"], run["n_collision_checks"])
        assert length == (pytest.approx(run["cost"]) if run["success"] else None)
    assert progress == sum(len(r["cost_history"]) for r in results["runs"])
    dynamic = sorted((r[6], r[2], r[7]) for r in rows if r[1] == "redarm_dynamic_Reach-v0_paused")
    assert dynamic == sorted((e["seed"], int(e["success"]), int(e["collision"]))
                             for e in results["episodes"])


def _eval_seeded(path: Path) -> dict:
    return _seeded(json.loads(path.read_text()))


@pytest.mark.slow
def test_eval_resumes_from_its_journal_and_refuses_other_options(tmp_path) -> None:
    ref, out = tmp_path / "ref.json", tmp_path / "cut.json"
    assert _redarm([*EVAL, "--json", str(ref)]).returncode == 0
    lines = ref.with_suffix(".jsonl").read_text().splitlines()
    assert len(lines) == 1 + 6
    out.with_suffix(".jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:20])
    done = _redarm([*EVAL, "--json", str(out), "--resume"])
    assert done.returncode == 0, done.stdout + done.stderr
    assert "2 episodes already done" in done.stdout
    assert _eval_seeded(out) == _eval_seeded(ref)
    refused = _redarm([*EVAL, "--seed", "1000001", "--json", str(out), "--resume"])
    assert refused.returncode == 2 and "differs in seed" in refused.stdout


@pytest.mark.slow
def test_ray_backend_equals_the_local_one(tmp_path, reference) -> None:
    pytest.importorskip("ray", reason="the ray backend needs the `cluster` extra")
    out = tmp_path / "ray"
    done = _redarm([*BENCH, "--out", str(out), "--backend", "ray"])  # a local Ray, 2 CPUs
    assert done.returncode == 0, done.stdout + done.stderr
    assert _bench_seeded(out) == _bench_seeded(reference)
