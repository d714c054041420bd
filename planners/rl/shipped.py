"""The shipped SB3 agent for ``redarm_gym/Avoid-v0`` (trained by ``redarm train``)."""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent / "models"
SHIPPED_MODEL = MODELS_DIR / "avoid_sac_her.zip"  # its training command: models/README.md


def shipped_agent_policy() -> str | None:
    """``"sb3:<path>"`` of the shipped model, or None if the checkout has none. Its SHA-256 is
    recorded beside it (``avoid_sac_her.zip.sha256``) and checked whenever it is loaded."""
    return f"sb3:{SHIPPED_MODEL}" if SHIPPED_MODEL.is_file() else None
