"""A View (one camera image of a board, with the truth), the boards shown in training and test
images, and their seeds.

Seeds: training images use seeds derived from --seed; the held-out test images use
--seed + TEST_SEED_OFFSET (never seen in training), the robustness images --seed + 2 * TEST_SEED_OFFSET.
View i of a run uses the generator seeded (seed, i), so any one image can be rendered again alone.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from baxter2048.vision.tile_model import CLASS_VALUES

TEST_SEED_OFFSET = 10**6


@dataclass
class View:
    """One camera image of a board, with the truth."""

    image_bgr: np.ndarray  # HxWx3 uint8
    board: np.ndarray  # 4x4 values shown
    corners: np.ndarray | None  # 4x2 true board corners in the image (TL, TR, BR, BL) when known


def random_board(rng: np.random.Generator) -> np.ndarray:
    """4x4 board whose cells are drawn uniformly from the 17 classes (every class well represented;
    real games are far more skewed toward small tiles and empty cells)."""
    return CLASS_VALUES[rng.integers(0, len(CLASS_VALUES), size=(4, 4))]


def progress_bar(total: int, desc: str, enabled: bool):
    """A tqdm bar on stderr (a no-op one when not enabled)."""
    return tqdm(total=total, desc=desc, disable=not enabled, leave=False, file=sys.stderr)


def render_views(source, seed: int, count: int, progress: bool = False, desc: str = "render"):
    """`count` views of random boards from `source` (anything with .view(board, rng)); view i uses
    the generator seeded (seed, i)."""
    bar = progress_bar(count, desc, progress)
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        yield source.view(random_board(rng), rng)
        bar.update(1)
    bar.close()
