"""The learning curve of a DQN run: validation reach rates over the steps, and the training games' max
tile. Drawn on a bare matplotlib Figure (no pyplot, no global backend)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure


def plot_learning_curve(log: dict, path: Path, *, eval_games: int, title: str) -> None:
    """log: the trainer's {"evaluations": [{step, reach: {tile: rate}}], "episodes": [{step, max_tile}]}."""
    fig = Figure(figsize=(11, 4))
    ax1, ax2 = fig.subplots(1, 2)
    ev = log["evaluations"]
    for t in ("128", "256", "512", "1024"):
        ax1.plot([e["step"] for e in ev], [100 * e["reach"][t] for e in ev], marker="o", label=f"reach {t}")
    ax1.set_xlabel("environment steps")
    ax1.set_ylabel(f"% of {eval_games} validation games (greedy)")
    ax1.set_ylim(0, 100)
    ax1.grid(alpha=0.3)
    ax1.legend()
    eps = log["episodes"]
    if eps:
        tiles = np.log2(np.maximum([e["max_tile"] for e in eps], 1))
        k = max(1, min(100, len(tiles) // 10))
        smooth = np.convolve(tiles, np.ones(k) / k, mode="valid")
        ax2.plot([e["step"] for e in eps][k - 1 :], smooth, label=f"{k}-episode mean")
        ticks = range(int(smooth.min()), int(math.ceil(smooth.max())) + 1)
        ax2.set_yticks(list(ticks), [str(2**t) for t in ticks])
        ax2.legend()
    ax2.set_xlabel("environment steps")
    ax2.set_ylabel("training max tile (geometric mean)")
    ax2.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
