"""Training callbacks: periodic checkpoints, success-rate evaluation on fixed seeds, Ctrl-C."""

from __future__ import annotations

import csv
import signal
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any

import gymnasium as gym
from stable_baselines3.common.callbacks import BaseCallback

from planners.evaluation import evaluate, summarize
from planners.rl.checkpoints import save_checkpoint, save_model
from planners.rl.metadata import ModelMetadata

EVAL_FIELDS = ("timesteps", "success_rate", "collision_rate", "mean_return", "mean_length")


def append_csv_row(path: Path, fields: tuple[str, ...], row: dict[str, float]) -> None:
    """Append ``row`` to the CSV file ``path`` (header ``fields`` first if the file is new)."""
    new = not path.is_file()
    with path.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        if new:
            w.writeheader()
        w.writerow(row)


def _rank(row: dict[str, float]) -> tuple[float, float, float]:
    """Order of evaluations: success rate, then fewer collisions, then return."""
    return (row["success_rate"], -row["collision_rate"], row["mean_return"])


class CheckpointEvery(BaseCallback):
    """Save a checkpoint every ``every`` env steps (counted over all envs)."""

    def __init__(self, every: int, out_dir: Path, template: ModelMetadata) -> None:
        super().__init__()
        self.every, self.out_dir, self.template = int(every), Path(out_dir), template
        self._last = 0

    def _on_training_start(self) -> None:
        self._last = self.num_timesteps

    def _on_step(self) -> bool:
        if self.every > 0 and self.num_timesteps - self._last >= self.every:
            self._last = self.num_timesteps
            save_checkpoint(self.model, self.out_dir, self.template)
        return True


class SuccessEval(BaseCallback):
    """Every ``every`` env steps, run ``episodes`` episodes on seeds ``seed, seed + 1, ...``.

    Logs ``eval/success_rate`` (and collision rate, return, length) to the SB3 logger, appends a
    row to ``out_dir/eval.csv`` and saves ``best_model`` whenever the evaluation improves:
    higher success rate, ties broken by lower collision rate, then higher return.
    """

    def __init__(
        self,
        make_env: Callable[[], gym.Env],
        every: int,
        episodes: int,
        seed: int,
        out_dir: Path,
        template: ModelMetadata,
    ) -> None:
        super().__init__()
        self.make_env, self.every, self.episodes, self.seed = make_env, int(every), episodes, seed
        self.out_dir, self.template = Path(out_dir), template
        self.best: tuple[float, float, float] | None = None
        self._last = 0
        self._env: gym.Env | None = None
        self.history: list[dict[str, float]] = []

    def _on_training_start(self) -> None:
        self._last = self.num_timesteps
        self._env = self.make_env()
        csv_path = self.out_dir / "eval.csv"
        if csv_path.is_file():  # resumed run: keep the curve and the best so far
            with csv_path.open() as f:
                rows = list(csv.DictReader(f))
            self.history = [{k: float(v) for k, v in r.items()} for r in rows]
            self.best = max((_rank(r) for r in self.history), default=None)
        elif self.every > 0 and self.num_timesteps == 0:
            self.evaluate_now()  # the untrained policy: first point of the curve

    def evaluate_now(self) -> dict[str, float]:
        """Evaluate the current model, log and record it; returns the CSV row."""
        if self._env is None:
            self._env = self.make_env()
        s = summarize("train", evaluate(self._env, self.model,
                                        self.episodes, self.seed))
        row = {
            "timesteps": float(self.num_timesteps),
            "success_rate": s.success_rate,
            "collision_rate": s.collision_rate,
            "mean_return": s.mean_return,
            "mean_length": s.mean_length,
        }
        for key in EVAL_FIELDS[1:]:
            self.logger.record(f"eval/{key}", row[key])
        self.logger.dump(self.num_timesteps)
        append_csv_row(self.out_dir / "eval.csv", EVAL_FIELDS, row)
        self.history.append(row)
        if self.best is None or _rank(row) > self.best:
            self.best = _rank(row)
            save_model(self.model, self.out_dir / "best_model.zip", self.template)
        return row

    def _on_step(self) -> bool:
        if self.every > 0 and self.num_timesteps - self._last >= self.every:
            self._last = self.num_timesteps
            self.evaluate_now()
        return True

    def _on_training_end(self) -> None:
        if self._env is not None:
            self._env.close()
            self._env = None


class FrozenActorWarmup(BaseCallback):
    """The actor's weights stay fixed until the model has ``steps`` env steps in total (a
    resumed run past them is not frozen again): SB3 trains only the
    critics (and SAC's entropy coefficient) meanwhile, so a critic that starts untrained, or
    trained for another reward, learns the values of the actor's behaviour before the actor
    follows its gradients. (The actor's parameters stop requiring gradients; SB3's optimizer
    then skips them.)"""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = int(steps)
        self.frozen = False

    def _set(self, frozen: bool) -> None:
        for p in self.model.actor.parameters():
            p.requires_grad_(not frozen)
        self.frozen = frozen

    def _on_training_start(self) -> None:
        if self.num_timesteps < self.steps:
            self._set(True)

    def _on_step(self) -> bool:
        if self.frozen and self.num_timesteps >= self.steps:
            self._set(False)
        return True

    def _on_training_end(self) -> None:
        if self.frozen:
            self._set(False)


class StopOnSigint(BaseCallback):
    """Ctrl-C sets a flag; training stops at the next step (a second Ctrl-C aborts)."""

    def __init__(self) -> None:
        super().__init__()
        self.interrupted = False
        self._previous: Any = None

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        self.interrupted = True
        signal.signal(signal.SIGINT, self._previous or signal.default_int_handler)

    def _on_training_start(self) -> None:
        self._previous = signal.signal(signal.SIGINT, self._handler)

    def _on_step(self) -> bool:
        return not self.interrupted

    def _on_training_end(self) -> None:
        if signal.getsignal(signal.SIGINT) == self._handler:
            signal.signal(signal.SIGINT, self._previous or signal.default_int_handler)
