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


def _actor_head(model: BaseAlgorithm, features: torch.Tensor) -> torch.Tensor:
    """The deterministic action in [-1, 1] from the actor's extracted ``features``."""
    if isinstance(model, SAC):
        return torch.tanh(model.actor.mu(model.actor.latent_pi(features)))
    if isinstance(model, TD3):
        return model.actor.mu(features)
    raise DemonstrationError(
        f"behaviour cloning needs a SAC or TD3 model, got {type(model).__name__}")


def deterministic_actions(model: BaseAlgorithm, obs: dict[str, torch.Tensor]) -> torch.Tensor:
    """The actor's deterministic action in [-1, 1] (with gradients) for a batch ``obs``."""
    actor = model.actor
    return _actor_head(model, actor.extract_features(obs, actor.features_extractor))


def _tensors(demos: Demonstrations, idx: np.ndarray) -> dict[str, torch.Tensor]:
    return {k: torch.as_tensor(v[idx]) for k, v in demos.observations.items()}


def extracted_features(model: BaseAlgorithm, demos: Demonstrations,
                       chunk: int = 4096) -> torch.Tensor:
    """The actor's features of every row of ``demos`` (N, features_dim), without gradients.

    Only valid for a feature extractor without trainable parameters (``GoalFeatures`` and its
    subclasses): then the features of a row never change during training and are computed
    once instead of once per epoch."""
    actor = model.actor
    if any(p.requires_grad for p in actor.features_extractor.parameters()):
        raise DemonstrationError("the feature extractor has trainable parameters")
    with torch.no_grad():
        parts = [actor.extract_features(_tensors(demos, np.arange(i, min(i + chunk, len(demos)))),
                                        actor.features_extractor)
                 for i in range(0, len(demos), chunk)]
    return torch.cat(parts)


def bc_loss(model: BaseAlgorithm, demos: Demonstrations) -> float:
    """Mean squared action error of ``model`` on all of ``demos`` (no gradient)."""
    with torch.no_grad():
        pred = _actor_head(model, extracted_features(model, demos))
        return float(torch.mean((pred - torch.as_tensor(demos.actions)) ** 2))


def clone(
    model: BaseAlgorithm,
    demos: Demonstrations,
    epochs: int,
    batch_size: int = 256,
    learning_rate: float = 1e-3,
    seed: int = 0,
    weight_decay: float = 0.0,
    validation: Demonstrations | None = None,
    validation_losses: list[float] | None = None,
) -> list[float]:
    """Fit ``model``'s actor to ``demos`` for ``epochs`` passes; the mean loss of each epoch.

    The actor's features are extracted once (``extracted_features``), then its head is trained
    (Adam, or AdamW with ``weight_decay`` > 0). With ``validation`` (held-out demonstrations,
    e.g. other seeds), the loss on them after each epoch is appended to ``validation_losses``
    (if given) and the actor keeps the weights of the epoch with the lowest one (early
    stopping). Deterministic
    for a given seed (shuffling and torch's generator are seeded). TD3's target actor is set to
    the trained actor.
    """
    if len(demos) == 0:
        raise DemonstrationError("no demonstrations to clone")
    if epochs < 1 or batch_size < 1 or not learning_rate > 0 or not weight_decay >= 0:
        raise DemonstrationError(
            f"epochs and batch_size must be >= 1, learning_rate > 0 and weight_decay >= 0, "
            f"got {epochs}, {batch_size}, {learning_rate}, {weight_decay}")
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    actor = model.actor
    params = [p for p in actor.parameters() if p.requires_grad]
    optimizer = (torch.optim.AdamW(params, lr=learning_rate, weight_decay=weight_decay)
                 if weight_decay > 0 else torch.optim.Adam(params, lr=learning_rate))
    features = extracted_features(model, demos)
    target = torch.as_tensor(demos.actions)
    held = None
    if validation is not None and len(validation):
        held = (extracted_features(model, validation), torch.as_tensor(validation.actions))
    best: tuple[float, dict] | None = None
    losses = []
    for _ in range(epochs):
        actor.set_training_mode(True)
        order = rng.permutation(len(demos))
        total = 0.0
        for start in range(0, len(order), batch_size):
            idx = order[start:start + batch_size]
            loss = torch.mean((_actor_head(model, features[idx]) - target[idx]) ** 2)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(idx)
        actor.set_training_mode(False)
        losses.append(total / len(order))
        if held is None:
            continue
        with torch.no_grad():
            val = float(torch.mean((_actor_head(model, held[0]) - held[1]) ** 2))
        if validation_losses is not None:
            validation_losses.append(val)
        if best is None or val < best[0]:
            best = (val, {k: v.clone() for k, v in actor.state_dict().items()})
    if best is not None:
        actor.load_state_dict(best[1])
    if isinstance(model, TD3):
        model.actor_target.load_state_dict(actor.state_dict())
    return losses
