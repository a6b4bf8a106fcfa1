"""Which images a training or test run uses: the hand camera, the screen through a homography, or a
mix; `auto` falls back to screens where the MuJoCo world cannot render."""

from __future__ import annotations

import sys

import numpy as np

from baxter2048.vision.hand_camera import HandCameraSource
from baxter2048.vision.screen_camera import ScreenCameraSource
from baxter2048.vision.views import View


class MixedSource:
    """Mostly hand-camera renders, a fraction `screen_fraction` of display screens through a random
    camera-like homography (other perspective, scale and background than the arm's poses give)."""

    def __init__(self, screen_fraction: float = 0.25):
        self.camera = HandCameraSource()
        self.screen = ScreenCameraSource()
        self.screen_fraction = screen_fraction

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        source = self.screen if rng.random() < self.screen_fraction else self.camera
        return source.view(board, rng)


def make_source(kind: str):
    if kind == "camera":
        return HandCameraSource()
    if kind == "screen":
        return ScreenCameraSource()
    if kind == "mixed":
        return MixedSource()
    raise ValueError(f"unknown image source {kind!r} (camera, screen or mixed)")


def resolve_source(kind: str):
    """`auto`: training images from the mixed source and test images from the hand camera when the
    MuJoCo world can render, else both from the screen source. Returns (name, train, test)."""
    if kind == "auto":
        try:
            return "mixed", make_source("mixed"), make_source("camera")
        except (ImportError, RuntimeError) as exc:
            print(f"train-digits: no hand camera ({exc}); using display screens", file=sys.stderr)
            kind = "screen"
    source = make_source(kind)
    test = source.camera if isinstance(source, MixedSource) else source
    return kind, source, test
