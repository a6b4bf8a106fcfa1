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


# Of a random board's cells, this many are empty; the others are drawn uniformly from the 16 values.
# Games show far more empty cells than one in 17, and an empty cell is where a glare's ramp, a
# neighbour's glow or a lamp's gradient shows most plainly: a quarter teaches the reader those.
EMPTY_FRACTION = 0.25


def random_board(rng: np.random.Generator, empty: float = EMPTY_FRACTION) -> np.ndarray:
    """4x4 board whose cells are empty with probability `empty`, else drawn uniformly from the 16 tile
    values (every value well represented; real games are far more skewed toward small tiles)."""
    values = CLASS_VALUES[rng.integers(1, len(CLASS_VALUES), size=(4, 4))]
    return np.where(rng.random((4, 4)) < empty, 0, values)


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
