"""Behaviour cloning into the SB3 actor itself: a plain torch loop on (observation, action).

The trained network is the actor of an ordinary SB3 model (SAC or TD3), so the result is saved
and loaded with SB3's own ``save``/``load`` and can be fine-tuned by SB3 afterwards. The loss is
the mean squared error between the actor's deterministic action (SAC: ``tanh`` of the Gaussian
mean; TD3: the actor's output), both in the normalised action box [-1, 1], and the expert's.
"""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

from planners.rl.demonstrations import DemonstrationError, Demonstrations


def deterministic_actions(model: BaseAlgorithm, obs: dict[str, torch.Tensor]) -> torch.Tensor:
    """The actor's deterministic action in [-1, 1] (with gradients) for a batch ``obs``."""
    if isinstance(model, SAC):
        mean, _, _ = model.actor.get_action_dist_params(obs)
        return torch.tanh(mean)
    if isinstance(model, TD3):
        return model.actor(obs)
    raise DemonstrationError(
        f"behaviour cloning needs a SAC or TD3 model, got {type(model).__name__}")


def _tensors(demos: Demonstrations, idx: np.ndarray) -> dict[str, torch.Tensor]:
    return {k: torch.as_tensor(v[idx]) for k, v in demos.observations.items()}


def bc_loss(model: BaseAlgorithm, demos: Demonstrations) -> float:
    """Mean squared action error of ``model`` on all of ``demos`` (no gradient)."""
    idx = np.arange(len(demos))
    with torch.no_grad():
        pred = deterministic_actions(model, _tensors(demos, idx))
        return float(torch.mean((pred - torch.as_tensor(demos.actions)) ** 2))


def clone(
    model: BaseAlgorithm,
    demos: Demonstrations,
    epochs: int,
    batch_size: int = 256,
    learning_rate: float = 1e-3,
    seed: int = 0,
) -> list[float]:
    """Fit ``model``'s actor to ``demos`` for ``epochs`` passes; the mean loss of each epoch.

    Deterministic for a given seed (shuffling and torch's generator are seeded). TD3's target
    actor is set to the trained actor.
    """
    if len(demos) == 0:
        raise DemonstrationError("no demonstrations to clone")
    if epochs < 1 or batch_size < 1 or not learning_rate > 0:
        raise DemonstrationError(
            f"epochs and batch_size must be >= 1 and learning_rate > 0, got {epochs}, "
            f"{batch_size}, {learning_rate}")
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    actor = model.actor
    optimizer = torch.optim.Adam(actor.parameters(), lr=learning_rate)
    target = torch.as_tensor(demos.actions)
    actor.set_training_mode(True)
    losses = []
    for _ in range(epochs):
        order = rng.permutation(len(demos))
        total = 0.0
        for start in range(0, len(order), batch_size):
            idx = order[start:start + batch_size]
            pred = deterministic_actions(model, _tensors(demos, idx))
            loss = torch.mean((pred - target[idx]) ** 2)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(idx)
        losses.append(total / len(order))
    actor.set_training_mode(False)
    if isinstance(model, TD3):
        model.actor_target.load_state_dict(actor.state_dict())
    return losses
