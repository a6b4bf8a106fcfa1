"""Which images a training or test run uses: the hand camera, the screen through a homography, either
of them under the world's reality distribution, or a mix; `auto` falls back to screens where the
MuJoCo world cannot render."""

from __future__ import annotations

import sys

import numpy as np

from baxter2048.vision.hand_camera import HandCameraSource
from baxter2048.vision.reality_camera import RealityHandCameraSource, RealityScreenSource
from baxter2048.vision.screen_camera import ScreenCameraSource
from baxter2048.vision.views import View

KINDS = ("camera", "screen", "mixed", "reality")


class MixedSource:
    """Each view from one of several sources, drawn with their weights. `camera` is the hand camera
    they share (for the stylus views)."""

    def __init__(self, parts, camera: HandCameraSource):
        self.parts = [p for p, _ in parts]
        w = np.array([w for _, w in parts], np.float64)
        self.weights = w / w.sum()
        self.camera = camera

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        return self.parts[int(rng.choice(len(self.parts), p=self.weights))].view(board, rng)


def make_source(kind: str):
    """camera: the MuJoCo hand camera with camera effects (blur, noise, gain, tint, gradient);
    screen: display screens through a random homography with those effects; mixed: 3/4 camera,
    1/4 screen; reality: 0.6 hand-camera renders in the world of a drawn nominal or hard reality
    (RealityHandCameraSource), 0.1 camera, 0.15 screens through a drawn camera and light, 0.15 screen."""
    if kind == "camera":
        return HandCameraSource()
    if kind == "screen":
        return ScreenCameraSource()
    if kind == "mixed":
        cam = HandCameraSource()
        return MixedSource([(cam, 0.75), (ScreenCameraSource(), 0.25)], cam)
    if kind == "reality":
        cam = HandCameraSource()
        parts = [(RealityHandCameraSource(cam), 0.6), (cam, 0.1), (RealityScreenSource(), 0.15),
                 (ScreenCameraSource(), 0.15)]
        return MixedSource(parts, cam)
    raise ValueError(f"unknown image source {kind!r} ({', '.join(KINDS)})")


def resolve_source(kind: str):
    """`auto`: training images from the reality mix and test images from the hand camera when the
    MuJoCo world can render, else both from the screen source. Returns (name, train, test)."""
    if kind == "auto":
        try:
            return "reality", make_source("reality"), make_source("camera")
        except (ImportError, RuntimeError) as exc:
            print(f"train-digits: no hand camera ({exc}); using display screens", file=sys.stderr)
            kind = "screen"
    source = make_source(kind)
    test = source.camera if isinstance(source, MixedSource) else source
    return kind, source, test
