"""Markdown tables: one renderer for ``redarm eval`` and the ``redarm bench`` report."""

from __future__ import annotations

import math
from collections.abc import Sequence

from planners.evaluation.summary import EvalSummary


def cell(value: object, fmt: str = "{:.3g}") -> str:
    """``value`` formatted with ``fmt``; None, NaN and inf as ``n/a``."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return fmt.format(value)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A Markdown table, columns padded to their widest cell."""
    table = [list(header), *[list(r) for r in rows]]
    widths = [max(len(r[i]) for r in table) for i in range(len(header))]
    lines = ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |"
             for r in table]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)


_COLUMNS = (
    ("policy", "policy", "{}"),
    ("episodes", "episodes", "{:d}"),
    ("success_rate", "success", "{:.1%}"),
    ("collision_rate", "collision", "{:.1%}"),
    ("timeout_rate", "timeout", "{:.1%}"),
    ("mean_motion_time", "motion time [s]", "{:.2f}"),
    ("mean_wall_time", "wall [s]", "{:.3f}"),
    ("mean_path_length", "path (succ.)", "{:.3f}"),
)


def format_table(summaries: Sequence[EvalSummary]) -> str:
    """A Markdown table of ``summaries``, one row per policy, with step-time percentiles."""
    header = [head for _, head, _ in _COLUMNS] + ["step ms median", "p99", "max"]
    rows = []
    for s in summaries:
        row = [cell(getattr(s, key), fmt) for key, _, fmt in _COLUMNS]
        t = s.step_time_ms
        rows.append([*row, cell(t.median, "{:.2f}"), cell(t.p99, "{:.1f}"),
                     cell(t.max, "{:.1f}")])
    return markdown_table(header, rows)
