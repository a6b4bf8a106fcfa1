"""Reading the board from a camera image: the C++ extractor finds the board and cuts 16 normalised
32x32 tiles; the tile MLP (tile_model) classifies each.

`found` is False when no board is seen (blank, noise, board cut off by the image border, ...):
then `values` is all zeros and `confidence` all zeros -- never a guess. A found board's cells whose
softmax probability is below CONFIDENCE_THRESHOLD should not be trusted (`reading.uncertain`):
the robot looks again instead of acting on them (a cell washed out by glare among them: the model
sees how much of each cell is near the clip level, see tile_model).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from baxter2048 import _core
from baxter2048.vision.tile_model import CLASS_VALUES, CONFIDENCE_THRESHOLD, features, load_model, predict

_v = _core.vision


@dataclass(frozen=True)
class BoardReading:
    """What the camera says about the board."""

    found: bool
    values: np.ndarray  # 4x4 int64 tile values (0 = empty); zeros when not found
    confidence: np.ndarray  # 4x4 float32 softmax probability of each cell's value; zeros when not found
    corners: np.ndarray  # 4x2 float32 board corners in image pixels (TL, TR, BR, BL); zeros when not found
    reason: str = ""  # why the board was not found
    threshold: float = field(default=CONFIDENCE_THRESHOLD)

    @property
    def uncertain(self) -> np.ndarray:
        """4x4 bool: cells whose confidence is below the threshold (all True when not found)."""
        return self.confidence < self.threshold

    @property
    def confident(self) -> bool:
        """The board was found and every cell is read with confidence at or above the threshold."""
        return bool(self.found and not self.uncertain.any())


def _not_found(reason: str) -> BoardReading:
    return BoardReading(
        found=False,
        values=np.zeros((4, 4), np.int64),
        confidence=np.zeros((4, 4), np.float32),
        corners=np.zeros((4, 2), np.float32),
        reason=reason,
    )


CHANNELS = ("bgr", "rgb")


def _check_image(image, channels: str) -> np.ndarray:
    if channels not in CHANNELS:
        raise ValueError(f"channels must be 'bgr' or 'rgb', got {channels!r}")
    a = np.asarray(image)
    if a.dtype != np.uint8:
        raise ValueError(f"image must be a uint8 array, got dtype {a.dtype}")
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"image must be HxWx3 ({channels.upper()}), got shape {a.shape}")
    return np.ascontiguousarray(a)


def classify_extraction(model, extraction) -> tuple[np.ndarray, np.ndarray]:
    """The 16 cells of a found extraction -> (values[16] int64, confidence[16] float32)."""
    idx, conf = predict(model, features(extraction.tiles, extraction.cells, model.inputs))
    return CLASS_VALUES[idx], conf


class BoardReader:
    """Extractor + tile classifier. Holds its own buffers: one reader per thread is fastest, but a
    reader is safe to share (the extractor locks)."""

    def __init__(self, weights: str | Path | None = None, options=None, threshold: float = CONFIDENCE_THRESHOLD,
                 model=None):
        """weights: a checkpoint (default: the shipped one); or `model`, a TileMLP in memory."""
        if model is not None:
            self.model, self.checkpoint_meta = model, {}
        else:
            self.model, self.checkpoint_meta = load_model(weights)
        self.extractor = _v.BoardExtractor(options if options is not None else _v.ExtractorOptions())
        self.threshold = float(threshold)

    def classify_tiles(self, tiles: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """N x 1024 normalised tiles and their N x 32 x 32 cells before normalisation (an
        extraction's `tiles` and `cells`) -> (values[N] int64, confidence[N] float32)."""
        idx, conf = predict(self.model, features(tiles, cells, self.model.inputs))
        return CLASS_VALUES[idx], conf

    def read(self, image, channels: str = "bgr", expected=None) -> BoardReading:
        """Reads an HxWx3 uint8 image whose channels are in the order `channels` ("bgr", as OpenCV and
        the C++ core give, or "rgb", as the simulator renders and most image libraries load). The
        board is found the same way in either order; the order weighs the tiles' luminance.
        `expected` (4x2 corners, TL TR BR BL): where the board should be (a robot that knows where its
        camera is): its outline is refined and verified there first, and the whole image searched only
        when that fails (BoardExtractor.extract_near) -- found or not, the same checks decide."""
        image = _check_image(image, channels)
        if expected is None:
            extraction = self.extractor.extract(image, channels)
        else:
            extraction = self.extractor.extract_near(image, np.asarray(expected, dtype=np.float64), channels)
        if not extraction.found:
            return _not_found(extraction.reason)
        values, conf = classify_extraction(self.model, extraction)
        return BoardReading(
            found=True,
            values=values.reshape(4, 4),
            confidence=conf.reshape(4, 4),
            corners=extraction.corners,
            threshold=self.threshold,
        )


_default_reader: BoardReader | None = None
_default_lock = threading.Lock()


def default_reader() -> BoardReader:
    """The shared reader with the shipped weights (created on first use)."""
    global _default_reader
    with _default_lock:
        if _default_reader is None:
            _default_reader = BoardReader()
        return _default_reader


def read_board(image, channels: str = "bgr") -> BoardReading:
    """Read the 2048 board in an HxWx3 uint8 image (channel order `channels`: "bgr" or "rgb") with the
    shipped model."""
    return default_reader().read(image, channels)
