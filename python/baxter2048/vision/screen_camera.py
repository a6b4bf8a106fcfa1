"""The phone screen as a camera might see it, without a MuJoCo world: the screen drawn by
baxter2048.display (or a screenshot of the original web game), put into a camera frame by a random
camera-like homography, with lighting, blur and sensor noise."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from baxter2048 import _core, display
from baxter2048.vision.views import View

_v = _core.vision

# The original web game's screenshots (test only, never trained on), in the shared reference data
# beside the source checkout.
_REPO = Path(__file__).resolve().parents[3]
WEB2048 = _REPO.parent / "shared" / "reference" / "web2048"

# The screen's looks in training, with their probabilities: the phone's own (display.BAXTER) and the
# original web game's on a small and on a wide screen (display.ORIGINAL, ORIGINAL_DESKTOP with the
# wide page's gaps); each font size varies by FONT_JITTER around the style's.
STYLE_MIX = (
    (display.BAXTER, display.LAYOUT, 0.5),
    (display.ORIGINAL, display.LAYOUT, 0.35),
    (display.ORIGINAL_DESKTOP, display.DESKTOP_LAYOUT, 0.15),
)
FONT_JITTER = (0.88, 1.12)


def random_camera_homography(
    rng: np.random.Generator, src_corners: np.ndarray, size: tuple[int, int], board_fraction=(0.35, 0.75)
) -> np.ndarray:
    """A homography putting the quadrilateral src_corners (4x2) into a width x height frame the way a
    camera roughly above it would: board side a random fraction of the frame's shorter side, random
    position, rotation up to 6 degrees, perspective (keystone) up to about 12 %."""
    w, h = size
    side = rng.uniform(*board_fraction) * min(w, h)
    angle = math.radians(rng.uniform(-6, 6))
    cx = rng.uniform(side * 0.6, w - side * 0.6)
    cy = rng.uniform(side * 0.6, h - side * 0.6)
    unit = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    kx, ky = rng.uniform(-0.12, 0.12, size=2)
    # Keystone: the far edge shrinks (a view from slightly to one side / behind).
    unit = unit * np.array([1 + kx * unit[:, 1] * 2, 1 + ky * unit[:, 0] * 2]).T
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    dst = (unit * side) @ rot.T + np.array([cx, cy])
    dst += rng.normal(0, 0.01 * side, size=dst.shape)
    return _v.perspective_transform(np.asarray(src_corners, np.float64), dst)


def apply_homography(h: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Nx2 points mapped by the 3x3 homography h (float32)."""
    p = np.c_[np.asarray(pts, np.float64), np.ones(len(pts))] @ np.asarray(h).T
    return (p[:, :2] / p[:, 2:3]).astype(np.float32)


def camera_effects(image_bgr: np.ndarray, rng: np.random.Generator, strength: float = 1.0) -> np.ndarray:
    """Lighting (gain, offset, colour tint, a linear gradient), optical blur and sensor noise."""
    h, w = image_bgr.shape[:2]
    out = np.ascontiguousarray(image_bgr)
    sigma = rng.uniform(0.0, 1.2) * strength
    if sigma > 0.3:
        out = _v.gaussian_blur(out, sigma)
    gain = rng.uniform(1 - 0.35 * strength, 1 + 0.15 * strength)
    gx, gy = rng.uniform(-0.25, 0.25, size=2) * strength
    ramp = (1 + gx * (np.arange(w, dtype=np.float32) / w - 0.5))[None, :] + (
        gy * (np.arange(h, dtype=np.float32) / h - 0.5)
    )[:, None]
    tint = (1 + rng.uniform(-0.06, 0.06, size=3) * strength).astype(np.float32)
    f = out.astype(np.float32)
    f *= (gain * ramp)[..., None]
    f *= tint
    f += np.float32(rng.uniform(-10, 10) * strength)
    noise = rng.standard_normal(f.shape, dtype=np.float32)
    noise *= np.float32(rng.uniform(0.5, 4.0) * strength)
    f += noise
    np.clip(f, 0, 255, out=f)
    return f.astype(np.uint8)


def as_camera_sees(
    image_bgr: np.ndarray, corners: np.ndarray, rng: np.random.Generator, size: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """A flat image of the board (corners 4x2 in it) put into a width x height camera frame by a random
    camera-like homography on a random background, with camera effects. Returns (image, corners in it)."""
    hom = random_camera_homography(rng, corners, size)
    bg = [float(c) for c in rng.integers(0, 256, size=3)]
    warped = _v.warp_perspective(image_bgr, hom, size[0], size[1], bg)
    return camera_effects(warped, rng), apply_homography(hom, corners)


def render_screen(board: np.ndarray, rng: np.random.Generator, style_mix=STYLE_MIX) -> tuple[np.ndarray, np.ndarray]:
    """(screen RGB image, board corners in it: TL, TR, BR, BL, continuous pixel coordinates) drawn by
    baxter2048.display in a style drawn from style_mix, with random font sizes and a random score."""
    k = rng.choice(len(style_mix), p=[m[2] for m in style_mix])
    style, layout, _ = style_mix[k]
    style = style.scaled(rng.uniform(*FONT_JITTER, size=len(style.font_steps) + 1))
    score = int(rng.integers(0, 400_000))
    screen = display.draw(board, score=score, best=score + int(rng.integers(0, 100_000)), layout=layout, style=style)
    x0, y0, x1, y1 = layout.board_px
    return screen, np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float32)


class ScreenCameraSource:
    """The phone screen drawn by baxter2048.display, seen through a random camera-like homography
    with lighting, blur and noise. Used where no MuJoCo world is available, and for development."""

    def __init__(self, size=(640, 480)):
        self.size = size

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        screen_rgb, corners = render_screen(board, rng)
        image, corners = as_camera_sees(np.ascontiguousarray(screen_rgb[..., ::-1]), corners, rng, self.size)
        return View(image, board, corners)


def web2048_views(directory: Path = WEB2048, warped: bool = False, seed: int = 0, size=(640, 480)):
    """The original web game's screenshots (test only, never trained on) with their labels, as they
    are or seen through a random camera-like perspective warp with blur, noise and lighting."""
    directory = Path(directory)
    labels = json.loads((directory / "labels.json").read_text())
    meta = json.loads((directory / "meta.json").read_text())
    for i, name in enumerate(sorted(labels)):
        bgr = _v.load_bgr(str(directory / name))
        x, y, w, h = meta[name]["board_bbox_px"]
        # Pixel centres at integer coordinates (the extractor's convention): edges at x - 0.5.
        corners = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], np.float32) - 0.5
        board = np.array(labels[name], np.int64)
        if warped:
            image, image_corners = as_camera_sees(bgr, corners, np.random.default_rng([seed, i]), size)
            yield View(image, board, image_corners)
        else:
            yield View(bgr, board, corners)
