"""The tile classifier: an MLP 1026 -> 500 (ReLU) -> 17 classes (empty, 2, 4, ..., 65536), after the
paper's one-hidden-layer network on the flattened 32x32 tile (the paper's stopped at 2048); its
checkpoints and its predictions.

Its input is the normalised tile and two more numbers (`features`): the fractions of the cell's
pixels, before normalisation, at or above BRIGHT_LEVELS. The normalisation takes the light's level
away, so a cell washed out by glare (every pixel near the clip level, its number gone) and an empty
cell give the same tile; the two fractions tell them apart, and the network learns from the data to
read the first as "could be anything" (low confidence) and the second as empty.

Checkpoints are read with torch.load(weights_only=True); a missing, corrupt or foreign file is a clear
error naming the file. Checkpoints of the tile-only network (format 1, 1024 inputs) still load.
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
# Grey levels (of the cells before normalisation) whose exceedance fractions join the tile: near the
# clip level (235: a washed-out cell's pixels in the drawn hard lights lay at 235 and above) and at it.
BRIGHT_LEVELS = (235, 250)
INPUTS = TILE_PIXELS + len(BRIGHT_LEVELS)
HIDDEN = 500
DEFAULT_WEIGHTS = Path(__file__).resolve().parents[1] / "assets" / "digits_mlp.pt"
CHECKPOINT_FORMAT = "baxter2048-digits-mlp-2"
_FORMATS = {"baxter2048-digits-mlp-1": TILE_PIXELS, CHECKPOINT_FORMAT: INPUTS}  # format -> inputs

# Below this softmax probability a cell is "uncertain". Chosen on held-out data (MODELS.md): at 0.9
# no confident error was measured on hand-camera renders, the web screenshots (as they are and
# camera-warped) or the robustness sets (glare, the stylus over tiles), while 98 % of hand-camera
# tiles are read above it; at 0.75 two glared cells were already confidently wrong.
CONFIDENCE_THRESHOLD = 0.9


class TileMLP(nn.Module):
    """INPUTS -> 500 ReLU -> 17 logits (inputs=TILE_PIXELS: the tile-only network of format 1)."""

    def __init__(self, hidden: int = HIDDEN, classes: int = len(CLASSES), inputs: int = INPUTS):
        super().__init__()
        self.hidden = nn.Linear(inputs, hidden)
        self.out = nn.Linear(hidden, classes)

    @property
    def inputs(self) -> int:
        return self.hidden.in_features

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(F.relu(self.hidden(x)))


def bright_fractions(cells: np.ndarray) -> np.ndarray:
    """N x len(BRIGHT_LEVELS) float32: the fraction of each cell's pixels (N x S x S uint8, before
    normalisation) at or above each of BRIGHT_LEVELS."""
    c = np.asarray(cells)
    c = c.reshape(len(c), -1)
    return np.stack([(c >= level).mean(axis=1) for level in BRIGHT_LEVELS], axis=1).astype(np.float32)


def features(tiles: np.ndarray, cells: np.ndarray, inputs: int = INPUTS) -> np.ndarray:
    """The classifier's input of N cells: the normalised tiles (N x S*S) and their cells' bright
    fractions, N x INPUTS float32 (inputs=TILE_PIXELS: the tiles alone, for format-1 models)."""
    t = np.asarray(tiles, np.float32).reshape(len(tiles), -1)
    if inputs == t.shape[1]:
        return np.ascontiguousarray(t)
    return np.ascontiguousarray(np.concatenate([t, bright_fractions(cells)], axis=1))


def class_indices(board: np.ndarray) -> np.ndarray:
    """The class index of every cell of a board of tile values, flattened row-major (int64)."""
    return np.array([CLASS_INDEX[int(v)] for v in np.asarray(board).reshape(-1)], np.int64)


def save_checkpoint(model: TileMLP, path: str | Path, meta: dict) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": CHECKPOINT_FORMAT if model.inputs == INPUTS else "baxter2048-digits-mlp-1",
        "classes": list(CLASSES),
        "tile_size": TILE_SIZE,
        "inputs": model.inputs,
        "hidden": model.hidden.out_features,
        # float16 on disk: half the size (1 MB, small enough to ship); loaded back as float32.
        "state_dict": {k: v.detach().cpu().to(torch.float16).clone() for k, v in model.state_dict().items()},
        "meta": json.dumps(meta),
    }
    torch.save(payload, path)


def load_model(path: str | Path | None = None) -> tuple[TileMLP, dict]:
    """Loads a checkpoint written by save_checkpoint (default: the shipped weights), checked: its
    format, classes and tile size, its weights' names and shapes, and that they are finite.
    Returns (model in eval mode, meta). Raises FileNotFoundError or ValueError naming the file."""
    path = Path(path) if path is not None else DEFAULT_WEIGHTS
    what = f"digits model checkpoint {path}"
    if not path.is_file():
        raise FileNotFoundError(f"digits model weights not found: {path} (train them: baxter2048 train-digits)")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types; its text is not ours to show (it suggests unsafe loads)
        raise ValueError(f"{what} is corrupt or not a checkpoint ({type(exc).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") not in _FORMATS:
        raise ValueError(f"{what} is not a baxter2048 digits checkpoint")
    if list(payload.get("classes", [])) != list(CLASSES) or payload.get("tile_size") != TILE_SIZE:
        raise ValueError(f"{what} has other classes or tile size than this code")
    hidden = payload.get("hidden")
    if isinstance(hidden, bool) or not isinstance(hidden, int) or not 1 <= hidden <= 1_000_000:
        raise ValueError(f"{what}: its hidden layer size {hidden!r} is not a positive whole number")
    model = TileMLP(hidden=hidden, inputs=_FORMATS[payload["format"]])
    weights = payload.get("state_dict")
    expected = {k: tuple(v.shape) for k, v in model.state_dict().items()}
    if not isinstance(weights, dict) or set(weights) != set(expected):
        raise ValueError(f"{what}: its weights are not those of the network it describes (expected "
                         f"{', '.join(expected)})")
    for k, shape in expected.items():
        v = weights[k]
        if not isinstance(v, torch.Tensor) or tuple(v.shape) != shape:
            got = tuple(v.shape) if isinstance(v, torch.Tensor) else type(v).__name__
            raise ValueError(f"{what}: its {k} has shape {got}, the network needs {shape}")
        if not v.is_floating_point() or not bool(torch.isfinite(v).all()):
            raise ValueError(f"{what}: its {k} holds values that are not finite numbers (NaN or infinite)")
    model.load_state_dict({k: v.float() for k, v in weights.items()})
    try:
        meta = json.loads(payload.get("meta", "{}"))
    except (TypeError, ValueError):
        raise ValueError(f"{what}: its meta is not JSON") from None
    model.eval()
    return model, meta


def predict(model: TileMLP, tiles: np.ndarray, batch: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """N x model.inputs float32 inputs (features) -> (class index [N] int64, softmax probability of
    it [N] float32)."""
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
