"""The confusion matrix of a tile-reading run as a PNG, and its per-class accuracy as a Markdown table."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baxter2048.vision.tile_model import CLASSES


def save_confusion_png(confusion, path: Path, title: str) -> None:
    import matplotlib  # imported when a plot is made: only this function needs it, and it sets a backend

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cm = np.asarray(confusion, np.float64)
    norm = cm / np.maximum(cm.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(9, 8))
    ax.imshow(norm, cmap="Blues", vmin=0, vmax=1)
    names = ["empty"] + [str(v) for v in CLASSES[1:]]
    ax.set_xticks(range(len(names)), names, rotation=60, fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    for i in range(len(names)):
        for j in range(len(names)):
            if cm[i, j]:
                ax.text(
                    j,
                    i,
                    int(cm[i, j]),
                    ha="center",
                    va="center",
                    fontsize=6,
                    color="white" if norm[i, j] > 0.5 else "black",
                )
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def accuracy_table(confusion) -> str:
    cm = np.asarray(confusion)
    lines = ["| class | tiles | correct | accuracy |", "|---|---:|---:|---:|"]
    for i, v in enumerate(CLASSES):
        n = int(cm[i].sum())
        ok = int(cm[i, i])
        lines.append(f"| {'empty' if v == 0 else v} | {n} | {ok} | {ok / n:.4%} |" if n else f"| {v} | 0 | 0 | - |")
    return "\n".join(lines)
