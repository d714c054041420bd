"""SHA-256 digests recorded beside model files: SB3 models are pickles, and loading one runs
code in it, so a model whose bytes changed since it was recorded is refused."""

from __future__ import annotations

import hashlib
from pathlib import Path

from planners.rl.errors import ModelFileError


def digest_path(model: Path) -> Path:
    """Where the digest of ``model`` is recorded: ``<model>.sha256`` beside it."""
    return model.with_name(model.name + ".sha256")


def sha256_of(path: Path) -> str:
    """Hex SHA-256 of the file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def record_digest(model: Path) -> Path:
    """Write ``<model>.sha256`` (``sha256sum`` format); returns its path."""
    out = digest_path(model)
    out.write_text(f"{sha256_of(model)}  {model.name}\n")
    return out


def check_digest(model: Path) -> bool:
    """True if a recorded digest exists and matches; False if none is recorded. Raises
    ``ModelFileError`` if the recorded digest does not match the file."""
    recorded = digest_path(model)
    if not recorded.is_file():
        return False
    expected = recorded.read_text().split()[0]
    actual = sha256_of(model)
    if actual != expected:
        raise ModelFileError(f"{model} does not match its recorded SHA-256 ({recorded}): "
                             f"expected {expected}, got {actual}; refusing to unpickle it")
    return True
