"""numba's on-disk cache, keyed by the content of every source a kernel compiles in.

numba stamps a cached kernel with its own file only: a kernel that inlines or calls functions of
other modules would load stale machine code after an edit there. ``cache_dir`` names a directory
by a hash of all the sources a group of kernels depends on (other sources, other directory) and
removes the stale directories of the same checkout; ``cached_njit`` decorates kernels to be
cached there. Nothing outside the cache directory is written; with no writable cache directory
the kernels are simply not cached.
"""

from __future__ import annotations

import hashlib
import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numba


def cache_dir(here: Path, sources: Sequence[str], tag: str = "kernel") -> str | None:
    """The numba cache directory (created) for the current ``sources`` (paths relative to
    ``here``, the directory of the kernels).

    First writable of ``NUMBA_CACHE_DIR`` (if set), ``here/__pycache__``, ``~/.cache/redarm_gym``;
    None if a source cannot be read or no directory written.
    """
    try:
        digest = hashlib.sha256(b"".join((here / name).read_bytes() for name in sources))
        bases = [Path(numba.config.CACHE_DIR)] if numba.config.CACHE_DIR else []
        bases += [here / "__pycache__", Path.home() / ".cache" / "redarm_gym"]
    except (OSError, RuntimeError):  # sources not on disk (zip, frozen) or no home directory
        return None
    tag = f"{tag}-" + hashlib.sha1(str(here.resolve()).encode()).hexdigest()[:8]
    for base in bases:
        path = base / f"{tag}-{digest.hexdigest()[:16]}"
        try:
            path.mkdir(parents=True, exist_ok=True)
            tempfile.TemporaryFile(dir=path).close()
        except OSError:
            continue
        for old in base.glob(f"{tag}-*"):
            if old != path:
                shutil.rmtree(old, ignore_errors=True)
        return str(path)
    return None


def cached_njit(directory: str | None) -> Callable[..., Callable[[Callable[..., Any]], Any]]:
    """A decorator factory: ``cached_njit(directory)(**options)`` is ``numba.njit(**options)``
    cached in ``directory`` (not cached when it is None).

    numba places a cache when the function is decorated, in ``config.CACHE_DIR`` if set: it is
    set to ``directory`` for that moment and restored.
    """
    def njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
        def decorate(func: Callable[..., Any]) -> Any:
            if directory is None:
                return numba.njit(**options)(func)
            saved = numba.config.CACHE_DIR
            numba.config.CACHE_DIR = directory
            try:
                return numba.njit(cache=True, **options)(func)
            finally:
                numba.config.CACHE_DIR = saved

        return decorate

    return njit
