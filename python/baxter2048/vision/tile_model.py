"""The tile classifier: an MLP 1024 -> 500 (ReLU) -> 17 classes (empty, 2, 4, ..., 65536), after the
paper's one-hidden-layer network (which stopped at 2048); its checkpoints and its predictions.

Checkpoints are read with torch.load(weights_only=True); a missing, corrupt or foreign file is a clear
error naming the file.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

CLASSES: tuple[int, ...] = (0,) + tuple(2**k for k in range(1, 17))  # empty, 2 .. 65536
CLASS_VALUES = np.array(CLASSES, np.int64)  # class index -> tile value
CLASS_INDEX = {v: i for i, v in enumerate(CLASSES)}
TILE_SIZE = 32
TILE_PIXELS = TILE_SIZE * TILE_SIZE
HIDDEN = 500
DEFAULT_WEIGHTS = Path(__file__).resolve().parents[1] / "assets" / "digits_mlp.pt"
CHECKPOINT_FORMAT = "baxter2048-digits-mlp-1"

# Below this softmax probability a cell is "uncertain". Chosen on held-out data (MODELS.md): at 0.9
# no confident error was measured on hand-camera renders, the web screenshots (as they are and
# camera-warped) or the robustness sets (glare, the stylus over tiles), while 98 % of hand-camera
# tiles are read above it; at 0.75 two glared cells were already confidently wrong.
CONFIDENCE_THRESHOLD = 0.9

# A cell whose grey pixels mostly sit near the sensor's clip level and whose normalised tile is flat
# shows nothing: a tile washed out by glare gives the same input as an empty cell (measured on drawn
# hard cameras and lights: every non-empty cell with a flat tile had at least half its pixels at 235
# or above, and 2 % of the empty cells, those under the glare, did). Such cells are left out of
# training unless empty, and the reader does not trust an "empty" read there.
BRIGHT_LEVEL = 235  # grey level (the cells before normalisation)
WASHED_FRACTION = 0.5  # of the cell's pixels at or above BRIGHT_LEVEL
FLAT_RMS = 0.1  # RMS of the normalised tile below which it is flat (an empty cell's noise: ~0.02-0.08)


class TileMLP(nn.Module):
    """1024 -> 500 ReLU -> 17 logits."""

    def __init__(self, hidden: int = HIDDEN, classes: int = len(CLASSES)):
        super().__init__()
        self.hidden = nn.Linear(TILE_PIXELS, hidden)
        self.out = nn.Linear(hidden, classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(F.relu(self.hidden(x)))


def flat_tiles(tiles: np.ndarray) -> np.ndarray:
    """N bool: normalised tiles (N x S*S) with nothing in them (RMS below FLAT_RMS)."""
    t = np.asarray(tiles, np.float32).reshape(len(tiles), -1)
    return np.sqrt((t**2).mean(axis=1)) < FLAT_RMS


def washed_out(cells: np.ndarray, tiles: np.ndarray) -> np.ndarray:
    """N bool: cells (N x S x S uint8, before normalisation) mostly near the clip level whose tiles
    (N x S*S, normalised) are flat."""
    bright = (np.asarray(cells).reshape(len(tiles), -1) >= BRIGHT_LEVEL).mean(axis=1) >= WASHED_FRACTION
    return bright & flat_tiles(tiles)


def class_indices(board: np.ndarray) -> np.ndarray:
    """The class index of every cell of a board of tile values, flattened row-major (int64)."""
    return np.array([CLASS_INDEX[int(v)] for v in np.asarray(board).reshape(-1)], np.int64)


def save_checkpoint(model: TileMLP, path: str | Path, meta: dict) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": CHECKPOINT_FORMAT,
        "classes": list(CLASSES),
        "tile_size": TILE_SIZE,
        "hidden": model.hidden.out_features,
        # float16 on disk: half the size (1 MB, small enough to ship); loaded back as float32.
        "state_dict": {k: v.detach().cpu().to(torch.float16).clone() for k, v in model.state_dict().items()},
        "meta": json.dumps(meta),
    }
    torch.save(payload, path)


def load_model(path: str | Path | None = None) -> tuple[TileMLP, dict]:
    """Loads a checkpoint written by save_checkpoint (default: the shipped weights).
    Returns (model in eval mode, meta). Raises FileNotFoundError or ValueError naming the file."""
    path = Path(path) if path is not None else DEFAULT_WEIGHTS
    if not path.is_file():
        raise FileNotFoundError(f"digits model weights not found: {path} (train them: baxter2048 train-digits)")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for truncated / foreign files
        raise ValueError(f"digits model checkpoint {path} is corrupt or not a checkpoint: {exc}") from exc
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"digits model checkpoint {path} is not a baxter2048 digits checkpoint")
    if list(payload.get("classes", [])) != list(CLASSES) or payload.get("tile_size") != TILE_SIZE:
        raise ValueError(f"digits model checkpoint {path} has other classes or tile size than this code")
    model = TileMLP(hidden=int(payload["hidden"]))
    try:
        model.load_state_dict({k: v.float() for k, v in payload["state_dict"].items()})
    except (RuntimeError, KeyError, TypeError) as exc:
        raise ValueError(f"digits model checkpoint {path} has bad weights: {exc}") from exc
    model.eval()
    return model, json.loads(payload.get("meta", "{}"))


def predict(model: TileMLP, tiles: np.ndarray, batch: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """N x 1024 float32 tiles -> (class index [N] int64, softmax probability of it [N] float32)."""
    idx, conf = [], []
    with torch.inference_mode():
        for i in range(0, len(tiles), batch):
            p = torch.softmax(model(torch.from_numpy(tiles[i : i + batch])), dim=1)
            c, k = p.max(dim=1)
            idx.append(k.numpy())
            conf.append(c.numpy())
    if not idx:
        return np.zeros(0, np.int64), np.zeros(0, np.float32)
    return np.concatenate(idx), np.concatenate(conf)
