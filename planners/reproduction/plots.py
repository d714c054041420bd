"""PNG figures of the paper reproduction (matplotlib, Agg, imported lazily)."""

from __future__ import annotations

from pathlib import Path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_success(curves: dict[str, list[float]], budgets: list[float], path: Path,
                 paper: dict[str, float] | None = None) -> Path:
    """Fig. 7: success rate [%] against planning-time budget [s], one curve per planner."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, ys in curves.items():
        ax.semilogx(budgets, [100 * y for y in ys], marker="o", label=name)
    for (label, value), marker in zip((paper or {}).items(), "xP^v", strict=False):
        ax.scatter([30.0], [100 * value], marker=marker, s=60, color="k", label=f"paper: {label}")
    ax.set_xlabel("planning-time budget [s]")
    ax.set_ylabel("success rate [%]")
    ax.set_ylim(-3, 103)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Success rate against planning budget (static scenarios)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_cost(quartiles: dict[str, dict], times: list[float], path: Path) -> Path:
    """Fig. 8: path cost / best known cost against planning time, median and quartile band."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, q in quartiles.items():
        pts = [(t, m, lo, hi) for t, m, lo, hi in zip(times, q["median"], q["q25"], q["q75"],
                                                     strict=True) if m is not None]
        if not pts:
            continue
        t, m, lo, hi = zip(*pts, strict=True)
        (line,) = ax.semilogx(t, m, label=f"{name} (solved {q['solved'][-1]:.0%})")
        ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.15)
    ax.set_xlabel("planning time [s]")
    ax.set_ylabel("path cost / best cost found by any planner")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("Path-cost convergence (median, quartiles over solved scenarios)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
