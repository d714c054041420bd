"""Q-filtered behaviour cloning during RL: the actor keeps imitating the expert where the critic
says the expert's action is better (Nair et al. 2018, "Overcoming exploration in RL with
demonstrations").

``QFilteredBC`` is an SB3 callback: every ``every`` env steps (the run's ``train_freq``), once
SB3 trains, it samples ``batch_size`` expert (observation, action) pairs and takes one Adam
step (its own optimizer, rate ``learning_rate``) on the actor's mean squared error between its
deterministic action and the expert's, counted only on the rows where the smaller of the two
critics rates the expert's action at least as high as the actor's (no step when there is
none). Interleaved with SAC's own
updates, this anchors the fine-tuned actor to the demonstrations while the critic learns a new
training reward, and lets go wherever RL has found something better. Nothing of it is saved
with the model (a callback), so the file stays a plain SB3 SAC.
"""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback

from planners.rl.bc import deterministic_actions
from planners.rl.demonstrations import DemonstrationError, Demonstrations


class QFilteredBC(BaseCallback):
    """The module docstring's BC step; ``history`` holds (timesteps, loss, kept fraction)."""

    def __init__(self, demos: Demonstrations, every: int, learning_starts: int = 0,
                 batch_size: int = 256, learning_rate: float = 3e-4, seed: int = 0) -> None:
        super().__init__()
        if len(demos) == 0:
            raise DemonstrationError("no demonstrations for Q-filtered behaviour cloning")
        if every < 1 or batch_size < 1 or not learning_rate > 0:
            raise DemonstrationError(
                f"every and batch_size must be >= 1 and learning_rate > 0, got {every}, "
                f"{batch_size}, {learning_rate}")
        self.demos, self.every, self.learning_starts = demos, int(every), int(learning_starts)
        self.batch_size, self.learning_rate = int(batch_size), float(learning_rate)
        self.rng = np.random.default_rng(seed)
        self.optimizer: torch.optim.Optimizer | None = None
        self.history: list[tuple[int, float, float]] = []
        self._count = 0

    def _on_training_start(self) -> None:
        if not isinstance(self.model, SAC):
            raise DemonstrationError(
                f"Q-filtered BC needs a SAC model, got {type(self.model).__name__}")
        # every actor weight, also while a warm-up has frozen them (it starts after that)
        self.optimizer = torch.optim.Adam(list(self.model.actor.parameters()),
                                          lr=self.learning_rate)

    def step_once(self) -> tuple[float, float]:
        """One Q-filtered BC step on a random expert batch: (loss, fraction of rows kept)."""
        model = self.model
        idx = self.rng.integers(0, len(self.demos), self.batch_size)
        obs = {k: torch.as_tensor(v[idx]) for k, v in self.demos.observations.items()}
        expert = torch.as_tensor(self.demos.actions[idx])
        model.actor.set_training_mode(True)
        ours = deterministic_actions(model, obs)
        with torch.no_grad():
            q_expert = torch.min(torch.cat(model.critic(obs, expert), dim=1), dim=1).values
            q_ours = torch.min(torch.cat(model.critic(obs, ours.detach()), dim=1), dim=1).values
            keep = (q_expert >= q_ours).float()
        if not keep.any():  # no step at all (Adam's momentum would still move the weights)
            model.actor.set_training_mode(False)
            return 0.0, 0.0
        per_row = torch.mean((ours - expert) ** 2, dim=1)
        loss = torch.sum(per_row * keep) / keep.sum()
        assert self.optimizer is not None
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()
        model.actor.set_training_mode(False)
        return float(loss.item()), float(keep.mean().item())

    def _on_step(self) -> bool:
        self._count += 1
        if self._count % self.every == 0 and self.num_timesteps > self.learning_starts:
            loss, kept = self.step_once()
            self.history.append((int(self.num_timesteps), loss, kept))
            if len(self.history) % 100 == 0:
                self.logger.record("demo_bc/loss", loss)
                self.logger.record("demo_bc/kept", kept)
        return True
