"""Where the shipped SB3 agent lives, if the repository has one."""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"


def shipped_agent_policy() -> str | None:
    """``"sb3:<path>"`` of the shipped model for ``redarm_gym/Avoid-v0``, or None if absent."""
    for candidate in sorted(MODELS_DIR.glob("*/model.zip")) + sorted(MODELS_DIR.glob("*.zip")):
        return f"sb3:{candidate}"
    return None
