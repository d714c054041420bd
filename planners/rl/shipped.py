"""The shipped SB3 agents (trained by ``redarm train``; commands in ``models/README.md``).

- ``SHIPPED_MODEL``: pure RL (SAC + HER, no demonstrations) on ``redarm_gym/Avoid-v0``.
- ``IMITATION_MODEL``: behaviour cloning + DAgger from the scripted expert on
  ``redarm_gym/Avoid-v1`` (``redarm train --imitate``).
- ``FINETUNED_MODEL``: cloning + one DAgger round from an expert with safety margins, with
  ``ClearanceFeatures``, then SAC + HER fine-tuning of that actor on ``redarm_gym/Avoid-v1``
  (``redarm train --imitate`` then ``redarm train --init-actor``).
- ``OBSERVATION_DAGGER_MODEL``: behaviour cloning + DAgger with ``ClearanceFeatures``, labelled
  by the observation-only scripted policy under an iteration budget (``redarm train --imitate
  --observation-only-expert``).
- ``MEMORYLESS_DAGGER_MODEL``: the same, labelled by that policy reset before every label, so
  that the label is a function of the observation (``--memoryless-expert``); the agent
  ``redarm bench`` adds to its policies.

Each file's SHA-256 is recorded beside it (``<name>.zip.sha256``) and checked whenever it is
loaded; its training curve is ``<name>_curve.csv`` (``timesteps``, ``success_rate``, ...).
"""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent / "models"
SHIPPED_MODEL = MODELS_DIR / "avoid_sac_her.zip"
IMITATION_MODEL = MODELS_DIR / "avoid_dagger.zip"
FINETUNED_MODEL = MODELS_DIR / "avoid_clear_sac.zip"
OBSERVATION_DAGGER_MODEL = MODELS_DIR / "avoid_obs_dagger.zip"
MEMORYLESS_DAGGER_MODEL = MODELS_DIR / "avoid_memoryless_dagger.zip"


def curve_path(model: Path) -> Path:
    """``models/x.zip`` -> ``models/x_curve.csv`` (the training curve shipped with it)."""
    return model.with_name(model.stem + "_curve.csv")


def shipped_agents() -> dict[str, Path]:
    """The shipped models present in this checkout, by a short name."""
    named = {"sac_her": SHIPPED_MODEL, "dagger": IMITATION_MODEL,
             "clear_sac": FINETUNED_MODEL, "obs_dagger": OBSERVATION_DAGGER_MODEL,
             "memoryless_dagger": MEMORYLESS_DAGGER_MODEL}
    return {name: path for name, path in named.items() if path.is_file()}


def shipped_agent_policy() -> str | None:
    """``"sb3:<path>"`` of the agent ``redarm bench`` runs beside the scripted policies: the
    best one trained on a v1 tier (``MEMORYLESS_DAGGER_MODEL``, then
    ``OBSERVATION_DAGGER_MODEL``), else the pure-RL model (``SHIPPED_MODEL``, trained on v0),
    or None if the checkout has none of them."""
    for model in (MEMORYLESS_DAGGER_MODEL, OBSERVATION_DAGGER_MODEL, SHIPPED_MODEL):
        if model.is_file():
            return f"sb3:{model}"
    return None
