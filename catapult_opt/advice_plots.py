"""The tornado figure of an optimum's sensitivities."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def tornado_figure(sensitivities: list, objective, problem_name: str, path: Path,
                   change: float = 0.1, rows: int = 15) -> Path:
    """Objective change for each input moved by +-``change`` of its value, largest on top.

    The changes are the linear estimates d(objective)/d(input) x change x value.
    """
    items = [s for s in sensitivities if s.value and s.elasticity == s.elasticity][:rows]
    items = items[::-1]  # largest at the top
    fig, ax = plt.subplots(figsize=(8, 0.35 * len(items) + 1.6))
    for k, s in enumerate(items):
        delta = s.derivative * change * s.value
        ax.barh(k, delta, color="C3" if delta > 0 else "C0", height=0.6)
        ax.barh(k, -delta, color="C0" if delta > 0 else "C3", height=0.6, alpha=0.35)
    ax.set_yticks(range(len(items)))
    ax.set_yticklabels([f"{s.path} = {s.value:g} {'' if s.unit == '-' else s.unit}".strip()
                        for s in items], fontsize=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel(f"change of the {objective.quantity} ({objective.unit}) for the input "
                  f"{change:+.0%} (solid) and {-change:+.0%} (faint)")
    ax.set_title(f"{problem_name}: what each input is worth to the {objective.label}",
                 fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
