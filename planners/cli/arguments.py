"""Argument types shared by the ``redarm`` subcommands (argparse ``type=`` callables)."""

from __future__ import annotations

import argparse
import json


def json_dict(text: str) -> dict:
    """A JSON object given on the command line."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise argparse.ArgumentTypeError(f"not valid JSON: {err}") from err
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError("expected a JSON object, e.g. '{\"n_obstacles\": 0}'")
    return value
