"""JSON-safe values and append-only JSON-lines files of finished work items (journals).

A journal's first line is a header naming the run's configuration; every later line is one
finished work item ``{"key": ..., "result": ...}``, appended and flushed as the item completes.
A run that dies leaves a valid journal (at worst a torn last line, which reading skips), so
``--resume`` can continue it without redoing finished items.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np


def json_safe(obj: object) -> object:
    """``obj`` with inf/NaN floats as None (strict JSON), tuples as lists, numpy scalars as
    Python numbers."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        return json_safe(obj.item())
    return obj


class JournalError(ValueError):
    """A journal that cannot be resumed: missing, unreadable, or of another configuration."""


class Journal:
    """An append-only JSONL file of the finished items of one run of ``config``.

    ``Journal(path, config, resume=False)`` starts a new file (replacing an old one);
    ``resume=True`` reads the finished items of an existing file and appends to it, after
    checking that it was written for the same ``config`` (else :class:`JournalError`).
    ``config`` is any JSON-ready dict; it is compared after a JSON round trip. ``path=None``
    keeps the results in memory only (a run nobody will resume).
    """

    def __init__(self, path: Path | None, config: dict[str, Any], resume: bool = False
                 ) -> None:
        self.path = None if path is None else Path(path)
        self.config = json.loads(json.dumps(json_safe(config)))
        self.done: dict[str, Any] = {}
        if self.path is None:
            if resume:
                raise JournalError("nothing to resume without a journal file")
        elif resume:
            self._read()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_text(json.dumps({"journal": 1, "config": self.config}) + "\n")

    def _read(self) -> None:
        assert self.path is not None
        if not self.path.is_file():
            raise JournalError(f"nothing to resume: {self.path} does not exist")
        lines = self.path.read_text().splitlines()
        try:
            header = json.loads(lines[0]) if lines else {}
        except json.JSONDecodeError:
            header = {}
        if "config" not in header:
            raise JournalError(f"{self.path} is not a journal of this program (no header)")
        if header["config"] != self.config:
            changed = sorted(k for k in set(header["config"]) | set(self.config)
                             if header["config"].get(k) != self.config.get(k))
            raise JournalError(
                f"cannot resume {self.path}: it was written with another configuration "
                f"(differs in {', '.join(changed)}); rerun with the options it was started "
                "with, or without --resume to start over")
        for line in lines[1:]:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line torn by a crash mid-write: that item runs again
            self.done[record["key"]] = record["result"]
        if lines and not self.path.read_bytes().endswith(b"\n"):
            with self.path.open("ab") as f:  # end the torn line so appends start afresh
                f.write(b"\n")

    def append(self, key: str, result: Any) -> None:
        """Record ``result`` (JSON-ready) of item ``key``: one ``os.write`` of a whole line,
        flushed to the OS, so a signal or a crash cannot leave half of it behind a good line."""
        line = json.dumps({"key": key, "result": json_safe(result)})
        if self.path is not None:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
            try:
                os.write(fd, (line + "\n").encode())
            finally:
                os.close(fd)
        self.done[key] = json.loads(line)["result"]
