"""The tile classifier: an MLP 1024 -> 500 (ReLU) -> 17 classes (empty, 2, 4, ..., 65536), after the
paper's one-hidden-layer network (which stopped at 2048), and its training data and training.

Readable top to bottom:

  1. classes, the network, checkpoints (torch.load(weights_only=True); a corrupt file is a clear error);
  2. boards with every class well represented;
  3. image sources: the MuJoCo hand camera looking at the phone from random arm poses around the
     viewing pose (baxter2048.sim), or, where no world is available, the phone screen
     (baxter2048.display) seen through a random camera-like homography with blur, noise and lighting;
  4. tiles: the C++ extractor finds the board; augmented copies are cut at jittered corners (small
     rotations, shifts, scales); "outlier" tiles (a stylus-like bar or glare over a cell, a grid cut
     half a cell off, the real stylus over the top row) are trained toward the uniform distribution
     so that they read as low confidence (outlier exposure) -- the robot then looks again instead of
     acting on a guess;
  5. training with a held-out split, evaluation on images from unseen seeds, the confusion matrix,
     the web2048 screenshots (as they are and camera-warped), and (5b) robustness: no board, a board
     cut off, glare, the stylus;
  6. the `baxter2048 train-digits` command (`--evaluate WEIGHTS` measures every figure of MODELS.md).

Seeds: training images use seeds derived from --seed; the held-out test images use --seed + 10**6
(never seen in training). The original web game's screenshots are only ever tested on.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from baxter2048 import _core

_v = _core.vision

# ---------------------------------------------------------------------------------------------
# 1. classes, network, checkpoints
# ---------------------------------------------------------------------------------------------
CLASSES: tuple[int, ...] = (0,) + tuple(2**k for k in range(1, 17))  # empty, 2 .. 65536
CLASS_INDEX = {v: i for i, v in enumerate(CLASSES)}
TILE_SIZE = 32
TILE_PIXELS = TILE_SIZE * TILE_SIZE
HIDDEN = 500
ASSETS = Path(__file__).resolve().parent / "assets"
DEFAULT_WEIGHTS = ASSETS / "digits_mlp.pt"
TEST_SEED_OFFSET = 10**6


class TileMLP(nn.Module):
    """1024 -> 500 ReLU -> 17 logits."""

    def __init__(self, hidden: int = HIDDEN, classes: int = len(CLASSES)):
        super().__init__()
        self.hidden = nn.Linear(TILE_PIXELS, hidden)
        self.out = nn.Linear(hidden, classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(F.relu(self.hidden(x)))


def save_checkpoint(model: TileMLP, path: str | Path, meta: dict) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": "baxter2048-digits-mlp-1",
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
    if not isinstance(payload, dict) or payload.get("format") != "baxter2048-digits-mlp-1":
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


# ---------------------------------------------------------------------------------------------
# 2. boards
# ---------------------------------------------------------------------------------------------
def random_board(rng: np.random.Generator) -> np.ndarray:
    """4x4 board whose cells are drawn uniformly from the 17 classes (every class well represented;
    real games are far more skewed toward small tiles and empty cells)."""
    return np.array(CLASSES, dtype=np.int64)[rng.integers(0, len(CLASSES), size=(4, 4))]


# ---------------------------------------------------------------------------------------------
# 3. image sources
# ---------------------------------------------------------------------------------------------
@dataclass
class View:
    """One camera image of a board, with the truth."""

    image_bgr: np.ndarray  # HxWx3 uint8
    board: np.ndarray  # 4x4 values shown
    corners: np.ndarray | None  # 4x2 true board corners in the image (TL, TR, BR, BL) when known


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


class ScreenCameraSource:
    """The phone screen drawn by baxter2048.display, seen through a random camera-like homography
    with lighting, blur and noise. Used where no MuJoCo world is available, and for development."""

    def __init__(self, size=(640, 480)):
        from baxter2048 import display  # imported here: only this source needs it

        self.display = display
        self.size = size

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        screen_rgb, corners = _render_screen(self.display, board, rng)
        h = random_camera_homography(rng, corners, self.size)
        bg = [float(c) for c in rng.integers(0, 256, size=3)]
        bgr = np.ascontiguousarray(screen_rgb[..., ::-1])
        warped = _v.warp_perspective(bgr, h, self.size[0], self.size[1], bg)
        return View(camera_effects(warped, rng), board, apply_homography(h, corners))


# Font-size variation of the tile numbers, per digit count (factor on display's sizes). The original
# web game's small-screen layout uses smaller 4- and 5-digit numbers than its desktop proportions,
# which display.py follows; training on both keeps the reader from depending on one font scale.
# The original's small screen: 1-2 digits x1.18, 3 digits x1.0, 1024/2048 x0.79, 4096/8192 x0.53 and
# 5 digits x0.62 of display.py's size.
FONT_SCALE = {1: (0.9, 1.25), 2: (0.9, 1.25), 3: (0.9, 1.1), 4: (0.5, 1.05), 5: (0.55, 1.05)}


def _render_screen(display, board: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(screen RGB image, board corners in it: TL, TR, BR, BL, continuous pixel coordinates) drawn by
    baxter2048.display with a random score and random font scales."""
    scales = {k: rng.uniform(*r) for k, r in FONT_SCALE.items()}
    original = display.tile_font_css

    def varied(value, cell_css):
        return original(value, cell_css) * scales[min(len(str(int(value))), 5)]

    display.tile_font_css = varied  # draw() looks the function up by name at call time
    try:
        score = int(rng.integers(0, 400_000))
        screen = display.draw(board, score=score, best=score + int(rng.integers(0, 100_000)))
    finally:
        display.tile_font_css = original
    x0, y0, x1, y1 = display.LAYOUT.board_px
    return screen, np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float32)


REPO = Path(__file__).resolve().parents[2]
HAND_CAMERA = "right_hand_camera"  # = sim.HAND_CAMERA
# The camera frame that looks straight down at the screen, image "up" = the screen's top (+x of
# Baxter's base): MuJoCo cameras look along -z with +y up, so the columns are x = -y_base,
# y = +x_base, z = +z_base.
_LOOK_DOWN = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def _rotation(axis_angle: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(axis_angle))
    if a < 1e-12:
        return np.eye(3)
    k = axis_angle / a
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * kx @ kx


class HandCameraSource:
    """The MuJoCo world's hand camera looking at the phone from random arm poses around the viewing
    pose (camera straight above the screen centre), with camera noise, blur and lighting changes.

    A random pose: the camera target is moved from the viewing pose (distance: see `poses`,
    sideways up to 8 mm, tilted up to 8 degrees, rolled up to 6 degrees) and the arm's joints are solved for it
    by damped Gauss-Newton on the world's own forward kinematics (finite differences of the camera
    pose), so the pose is exactly what MuJoCo renders."""

    def __init__(self, scene: str | Path | None = None):
        from baxter2048 import display, sim  # imported here: only this source needs them

        self.display = display
        self.world = _core.sim.World(str(sim.scene_path(scene)))  # the bare world: no game attached
        self.lower, self.upper = np.asarray(self.world.ctrl_range).T
        w, h = self.world.screen_size
        self.screen_centre = self.screen_to_world(np.array([[w / 2, h / 2]], np.float64))[0]
        self.q_view = np.asarray(sim.VIEWING_Q, np.float64)

    def _camera_error(self, q, p_star, r_star):
        self.world.set_qpos(q)
        t = self.world.camera_pose(HAND_CAMERA)
        r = t[:3, :3]
        rot_err = 0.5 * sum(np.cross(r[:, i], r_star[:, i]) for i in range(3))
        return np.r_[t[:3, 3] - p_star, 0.1 * rot_err]

    def solve_pose(self, q0, p_star, r_star, iterations=30, tol=1e-7):
        q = np.array(q0, np.float64)
        for _ in range(iterations):
            r = self._camera_error(q, p_star, r_star)
            if np.linalg.norm(r) < tol:
                break
            jac = np.empty((6, 7))
            for j in range(7):
                dq = np.zeros(7)
                dq[j] = 1e-6
                jac[:, j] = (self._camera_error(q + dq, p_star, r_star) - r) / 1e-6
            q = np.clip(q + np.linalg.solve(jac.T @ jac + 1e-6 * np.eye(7), -jac.T @ r), self.lower, self.upper)
        return q, float(np.linalg.norm(self._camera_error(q, p_star, r_star)))

    # Where the camera goes: half the images near the robot's own viewing pose (sim.VIEWING_Q: 17 cm
    # above the screen centre at 640 x 400, where the board is ~135 px wide), the rest closer or at
    # the camera's native 1280 x 800, so that the reader also works for other viewing poses.
    # (size, distance range in metres, probability)
    poses = (((640, 400), (0.15, 0.19), 0.5), ((640, 400), (0.08, 0.15), 0.25), ((1280, 800), (0.09, 0.22), 0.25))

    def random_pose(self, rng: np.random.Generator) -> tuple[np.ndarray, tuple[int, int]]:
        """(joint angles, render size) of a random camera pose around the viewing pose."""
        k = rng.choice(len(self.poses), p=[p[2] for p in self.poses])
        size, distances, _ = self.poses[k]
        d = rng.uniform(*distances)
        p = self.screen_centre + np.r_[rng.uniform(-0.008, 0.008, 2), d]
        tilt = rng.normal(0, 1, 3)
        tilt[2] = 0
        tilt *= math.radians(rng.uniform(0, 8)) / max(np.linalg.norm(tilt), 1e-9)
        r = _rotation(tilt) @ _LOOK_DOWN @ _rotation(np.r_[0, 0, math.radians(rng.uniform(-6, 6))])
        q, _ = self.solve_pose(self.q_view, p, r, iterations=12)
        return q, size

    def project(self, points_world: np.ndarray, width: int, height: int) -> np.ndarray:
        t = self.world.camera_pose(HAND_CAMERA)
        k = self.world.camera_intrinsics(HAND_CAMERA, width, height)
        pc = (points_world - t[:3, 3]) @ t[:3, :3]  # camera frame: x right, y up, looking along -z
        x = k[0, 0] * pc[:, 0] / -pc[:, 2] + k[0, 2]
        y = k[1, 2] - k[1, 1] * pc[:, 1] / -pc[:, 2]
        return np.c_[x, y].astype(np.float32) - 0.5  # pixel centres at integer coordinates

    def screen_to_world(self, px: np.ndarray) -> np.ndarray:
        """Screen-texture pixels (u right, v down, continuous) -> world points on the glass (as
        sim.World.pixel_to_world)."""
        hx, hy, hz = self.world.screen_half_size
        w_px, h_px = self.world.screen_size
        local = np.c_[px[:, 0] / w_px * 2 * hx - hx, hy - px[:, 1] / h_px * 2 * hy, np.full(len(px), hz)]
        pose = self.world.geom_pose("screen")
        return local @ pose[:3, :3].T + pose[:3, 3]

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        screen_rgb, corners_px = _render_screen(self.display, board, rng)
        self.world.set_screen_texture(np.ascontiguousarray(screen_rgb))
        q, (width, height) = self.random_pose(rng)
        self.world.set_qpos(q)
        rgb = self.world.render(HAND_CAMERA, width, height)
        corners = self.project(self.screen_to_world(np.asarray(corners_px, np.float64)), width, height)
        bgr = np.ascontiguousarray(rgb[..., ::-1])
        return View(camera_effects(bgr, rng), board, corners)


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


# ---------------------------------------------------------------------------------------------
# 4. tiles: extraction, augmentation, outliers
# ---------------------------------------------------------------------------------------------
OUTLIER = -1  # label of a tile trained toward the uniform distribution


def jitter_corners(corners: np.ndarray, rng: np.random.Generator, amount: float = 1.0) -> np.ndarray:
    """Small similarity jitter of the board corners: rotation up to 3 degrees, shift up to 2 % and
    scale up to 3 % of the board side (each cell moves by up to ~8 % of its side), plus corner noise."""
    c = np.asarray(corners, np.float64)
    centre = c.mean(axis=0)
    side = np.linalg.norm(c[1] - c[0])
    a = math.radians(rng.uniform(-3, 3) * amount)
    s = 1 + rng.uniform(-0.03, 0.03) * amount
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) * s
    shift = rng.uniform(-0.02, 0.02, size=2) * side * amount
    out = (c - centre) @ rot.T + centre + shift + rng.normal(0, 0.003 * side * amount, size=c.shape)
    return out.astype(np.float32)


def cell_centres(corners: np.ndarray, padding: float) -> np.ndarray:
    """16x2 image positions of the cell centres for a board with these corners."""
    unit = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)
    h = _v.perspective_transform(unit, np.asarray(corners, np.float64))
    pitch = (1 - padding) / 4
    cs = padding + np.arange(4) * pitch + (1 - 5 * padding) / 8
    grid = np.array([[x, y] for y in cs for x in cs])
    return apply_homography(h, grid)


def _draw_occluder(image: np.ndarray, centre, board_side: float, rng: np.random.Generator, kind: str):
    """Draws on a copy of image (BGR) a stylus-like bar ending over `centre`, or a glare blob on it,
    within a window of +-0.8 board sides around it (cheap on large images). Returns (new image,
    mask HxW uint8 of strongly changed pixels)."""
    h, w = image.shape[:2]
    half = int(0.8 * board_side)
    cx, cy = int(centre[0]), int(centre[1])
    x0, x1 = max(0, cx - half), min(w, cx + half)
    y0, y1 = max(0, cy - half), min(h, cy + half)
    out = image.copy()
    mask = np.zeros((h, w), np.uint8)
    if x1 <= x0 or y1 <= y0:
        return out, mask
    yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
    f = out[y0:y1, x0:x1].astype(np.float32)
    if kind == "bar":
        ang = rng.uniform(0, 2 * math.pi)
        width = rng.uniform(0.05, 0.14) * board_side
        tip = np.asarray(centre, np.float32) + rng.normal(0, 0.03 * board_side, 2)
        d = np.array([math.cos(ang), math.sin(ang)], np.float32)
        rx, ry = xx - tip[0], yy - tip[1]
        along = rx * d[0] + ry * d[1]
        across = np.abs(-rx * d[1] + ry * d[0])
        inside = (along >= 0) & (across <= width / 2) | (rx**2 + ry**2 <= (width / 2) ** 2)
        shade = rng.uniform(15, 130)
        colour = np.array([shade, shade, shade * rng.uniform(0.9, 1.1)], np.float32)
        light = 1 + 0.5 * (1 - across / (width / 2 + 1e-6)).clip(0, 1)  # a round rod catches light
        f[inside] = (colour[None, :] * light[inside][:, None]).clip(0, 255)
        changed = inside
    else:  # glare: a bright, often saturating blob
        r = rng.uniform(0.04, 0.15) * board_side
        c = np.asarray(centre, np.float32) + rng.normal(0, 0.03 * board_side, 2)
        amp = rng.uniform(150, 400)
        blob = amp * np.exp(-((xx - c[0]) ** 2 + (yy - c[1]) ** 2) / (2 * r * r))
        f += blob[..., None]
        changed = blob > 60
    out[y0:y1, x0:x1] = np.clip(f, 0, 255).astype(np.uint8)
    mask[y0:y1, x0:x1] = changed.astype(np.uint8) * 255
    return out, mask


@dataclass
class TileSet:
    tiles: np.ndarray  # N x 1024 float32
    labels: np.ndarray  # N int64 class index, or OUTLIER
    image_ids: np.ndarray  # N int64: which image a tile came from (for splits)


def harvest_tiles(
    views,
    extractor,
    rng: np.random.Generator,
    augment: int = 5,
    outliers_per_image: float = 1.0,
    progress=None,
) -> tuple[TileSet, dict]:
    """Tiles from camera views: the extractor's own detection (as at run time) plus `augment` copies
    cut at jittered corners, plus outlier tiles. Returns the set and counts (images where the board
    was not found, or found in the wrong place, are counted and skipped)."""
    tiles, labels, ids = [], [], []  # ids: the index of the image each tile came from
    stats = {"images": 0, "not_found": 0, "misplaced": 0, "outlier_tiles": 0}
    padding = extractor.padding
    for n, view in enumerate(views):
        stats["images"] += 1
        if progress is not None:
            progress.update(1)
        first = len(labels)
        image = np.ascontiguousarray(view.image_bgr)
        e = extractor.extract(image)
        if not e.found:
            stats["not_found"] += 1
            continue
        side = float(np.linalg.norm(e.corners[1] - e.corners[0]))
        if view.corners is not None and np.abs(e.corners - view.corners).max() > 0.03 * side:
            stats["misplaced"] += 1
            continue
        y = np.array([CLASS_INDEX[int(v)] for v in view.board.reshape(-1)], np.int64)
        tiles.append(e.tiles)
        labels.append(y)
        for _ in range(augment):
            a = extractor.extract_at(image, jitter_corners(e.corners, rng))
            tiles.append(a.tiles)
            labels.append(y)
        # Outliers: occluders or glare over cells; cells covered a lot -> OUTLIER, barely -> their
        # label, in between -> left out (ambiguous).
        k = int(outliers_per_image) + (rng.random() < outliers_per_image % 1)
        centres = cell_centres(e.corners, padding)
        for _ in range(k):
            kind = "bar" if rng.random() < 0.5 else "glare"
            occluded, mask = _draw_occluder(image, centres[rng.integers(16)], side, rng, kind)
            o = extractor.extract_at(occluded, jitter_corners(e.corners, rng, 0.5))
            m = extractor.extract_at(np.ascontiguousarray(np.repeat(mask[..., None], 3, axis=2)), e.corners)
            cover = m.cells.reshape(16, -1).mean(axis=1) / 255.0
            for i in range(16):
                if cover[i] > 0.2:
                    tiles.append(o.tiles[i : i + 1])
                    labels.append(np.array([OUTLIER]))
                    stats["outlier_tiles"] += 1
                elif cover[i] < 0.01:
                    tiles.append(o.tiles[i : i + 1])
                    labels.append(y[i : i + 1])
        # A grid cut half a cell off: every cell straddles two -> outliers.
        if rng.random() < 0.3 * outliers_per_image:
            c = np.asarray(e.corners, np.float64)
            step = (c[1] - c[0]) if rng.random() < 0.5 else (c[3] - c[0])
            shifted = (c + step * rng.choice([-1, 1]) * rng.uniform(0.09, 0.14)).astype(np.float32)
            s = extractor.extract_at(image, shifted)
            tiles.append(s.tiles)
            labels.append(np.full(16, OUTLIER))
            stats["outlier_tiles"] += 16
        ids.extend([n] * sum(len(y_) for y_ in labels[first:]))
    ts = TileSet(
        np.concatenate(tiles).astype(np.float32) if tiles else np.zeros((0, TILE_PIXELS), np.float32),
        np.concatenate(labels).astype(np.int64) if labels else np.zeros(0, np.int64),
        np.asarray(ids, np.int64),
    )
    return ts, stats


def harvest_stylus(cam, seed: int, count: int, extractor, rng: np.random.Generator, progress=None):
    """Tiles from hand-camera views with the real stylus over the board's top row (stylus_view):
    detected as at run time; cells the stylus covers by more than 10 % are outliers, cells it does
    not touch keep their label, the few in between are left out."""
    tiles, labels = [], []
    for i in range(count):
        r = np.random.default_rng([seed, 500_000 + i])
        view, cover = stylus_view(cam, random_board(r), r)
        e = extractor.extract(view.image_bgr)
        if progress is not None:
            progress.update(1)
        if not e.found or np.abs(e.corners - view.corners).max() > 0.03 * np.linalg.norm(
            view.corners[1] - view.corners[0]
        ):
            continue
        y = np.array([CLASS_INDEX[int(v)] for v in view.board.reshape(-1)], np.int64)
        y = np.where(cover > 0.1, OUTLIER, y)
        keep = (cover > 0.1) | (cover < 0.005)
        for t in (e.tiles, extractor.extract_at(view.image_bgr, jitter_corners(e.corners, rng, 0.5)).tiles):
            tiles.append(t[keep])
            labels.append(y[keep])
    if not tiles:
        return np.zeros((0, TILE_PIXELS), np.float32), np.zeros(0, np.int64)
    return np.concatenate(tiles).astype(np.float32), np.concatenate(labels)


# ---------------------------------------------------------------------------------------------
# 5. training and evaluation
# ---------------------------------------------------------------------------------------------
@dataclass
class TrainConfig:
    seed: int = 0
    tiles: int = 14_000  # camera tiles before augmentation (the paper: 14,034)
    augment: int = 5  # jittered copies per image (the paper: x6 in all, 84,204 tiles)
    outliers: float = 3.0  # occluder/glare images per view
    stylus_fraction: float = 0.25  # extra views with the real stylus over the top row, per view
    epochs: int = 20
    batch: int = 256
    lr: float = 1e-3
    validation_fraction: float = 0.1
    test_images: int = 250  # held-out images from unseen seeds
    source: str = "auto"  # camera (MuJoCo hand camera), screen (display + homography), mixed, auto
    threads: int = 1
    progress: bool = True


def _progress(total, desc, enabled):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=not enabled, leave=False, file=sys.stderr)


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


def render_views(source, seed: int, count: int, progress: bool = False, desc: str = "render"):
    """`count` views of random boards; view i uses the generator seeded (seed, i)."""
    bar = _progress(count, desc, progress)
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        yield source.view(random_board(rng), rng)
        bar.update(1)
    bar.close()


def _loss(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    known = labels >= 0
    loss = logits.new_zeros(())
    if known.any():
        loss = loss + F.cross_entropy(logits[known], labels[known], reduction="sum")
    if (~known).any():
        # Outlier exposure: cross-entropy toward the uniform distribution.
        loss = loss + (-F.log_softmax(logits[~known], dim=1).mean(dim=1)).sum()
    return loss / len(labels)


def predict(model: TileMLP, tiles: np.ndarray, batch: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """(class index [N], softmax probability of it [N])."""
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


def fit(train: TileSet, val: TileSet, cfg: TrainConfig) -> tuple[TileMLP, list[dict]]:
    torch.manual_seed(cfg.seed)
    model = TileMLP()
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    steps = cfg.epochs * math.ceil(len(train.tiles) / cfg.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=cfg.lr, total_steps=max(steps, 1))
    x = torch.from_numpy(train.tiles)
    y = torch.from_numpy(train.labels)
    gen = torch.Generator().manual_seed(cfg.seed)
    history, best, best_state = [], -1.0, None
    bar = _progress(steps, "train", cfg.progress)
    for epoch in range(cfg.epochs):
        model.train()
        order = torch.randperm(len(x), generator=gen)
        total = 0.0
        for i in range(0, len(x), cfg.batch):
            b = order[i : i + cfg.batch]
            loss = _loss(model(x[b]), y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss.detach()) * len(b)
            bar.update(1)
        model.eval()
        known = val.labels >= 0
        k, c = predict(model, val.tiles[known])
        acc = float((k == val.labels[known]).mean()) if known.any() else float("nan")
        history.append({"epoch": epoch + 1, "loss": total / len(x), "val_tile_accuracy": acc})
        bar.set_postfix(loss=f"{total / len(x):.4f}", val=f"{acc:.5f}")
        if acc >= best:
            best, best_state = acc, {n: t.clone() for n, t in model.state_dict().items()}
    bar.close()
    if best_state is not None:
        model.load_state_dict(best_state)
    model.eval()
    return model, history


def evaluate_views(model: TileMLP, extractor, views, threshold: float) -> dict:
    """Reads every view as at run time (detection, no augmentation) and scores it."""
    truth, pred, conf, boards_ok, not_found, n = [], [], [], 0, 0, 0
    for view in views:
        n += 1
        e = extractor.extract(np.ascontiguousarray(view.image_bgr))
        if not e.found:
            not_found += 1
            continue
        k, c = predict(model, e.tiles)
        t = np.array([CLASS_INDEX[int(v)] for v in view.board.reshape(-1)])
        truth.append(t)
        pred.append(k)
        conf.append(c)
        boards_ok += bool((k == t).all())
    return score_predictions(truth, pred, conf, threshold, images=n, not_found=not_found, boards_ok=boards_ok)


def score_predictions(truth, pred, conf, threshold, images, not_found, boards_ok) -> dict:
    t = np.concatenate(truth) if truth else np.zeros(0, np.int64)
    p = np.concatenate(pred) if pred else np.zeros(0, np.int64)
    c = np.concatenate(conf) if conf else np.zeros(0, np.float32)
    wrong = p != t
    confident = c >= threshold
    cm = np.zeros((len(CLASSES), len(CLASSES)), np.int64)
    np.add.at(cm, (t, p), 1)
    found = images - not_found
    return {
        "images": images,
        "not_found": not_found,
        "tiles": int(len(t)),
        "tile_accuracy": float((~wrong).mean()) if len(t) else float("nan"),
        "board_exact": boards_ok / found if found else float("nan"),
        "errors": int(wrong.sum()),
        "confident_errors": int((wrong & confident).sum()),
        "confident_error_rate": float((wrong & confident).mean()) if len(t) else float("nan"),
        "uncertain_fraction": float((~confident).mean()) if len(t) else float("nan"),
        "threshold": threshold,
        "confusion": cm.tolist(),
    }


WEB2048 = REPO.parent / "shared" / "reference" / "web2048"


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
            rng = np.random.default_rng([seed, i])
            hom = random_camera_homography(rng, corners, size)
            bg = [float(c) for c in rng.integers(0, 256, size=3)]
            image = camera_effects(_v.warp_perspective(bgr, hom, size[0], size[1], bg), rng)
            yield View(image, board, apply_homography(hom, corners))
        else:
            yield View(bgr, board, corners)


# ---------------------------------------------------------------------------------------------
# 5b. robustness: no board, a board cut off, glare, the stylus over tiles
# ---------------------------------------------------------------------------------------------
def _read(model, extractor, image):
    e = extractor.extract(np.ascontiguousarray(image))
    if not e.found:
        return None
    k, c = predict(model, e.tiles)
    return np.asarray(CLASSES)[k], c


def _tile_outcomes(values, conf, board, threshold, mask=None) -> dict:
    """Counts over the tiles (or those where mask): correct+confident, uncertain, confident-wrong."""
    t = np.asarray(board).reshape(-1)
    m = np.ones(16, bool) if mask is None else np.asarray(mask).reshape(-1)
    ok = values == t
    sure = conf >= threshold
    return {
        "tiles": int(m.sum()),
        "correct_confident": int((ok & sure & m).sum()),
        "uncertain": int((~sure & m).sum()),
        "confident_wrong": int((~ok & sure & m).sum()),
    }


def _add(total: dict, part: dict) -> None:
    for k, v in part.items():
        total[k] = total.get(k, 0) + v


def stylus_view(cam: HandCameraSource, board: np.ndarray, rng: np.random.Generator):
    """A hand-camera view where the real stylus (fixed in the camera's view, at the top of the
    image) lies over the board's top row; returns (view, per-cell stylus coverage [16])."""
    screen_rgb, corners_px = _render_screen(cam.display, board, rng)
    corners_world = cam.screen_to_world(np.asarray(corners_px, np.float64))
    width, height = 640, 400
    d = rng.uniform(0.09, 0.13)
    target = np.array([rng.uniform(330, 430), rng.uniform(4, 30)])  # a top-row cell's top under the stylus
    col = rng.integers(4)
    p = cam.screen_centre + np.r_[0, 0, d]
    q = cam.q_view
    for _ in range(3):  # move the camera until the chosen cell's top edge is at `target`
        q, _ = cam.solve_pose(q, p, _LOOK_DOWN, iterations=15)
        cam.world.set_qpos(q)
        c = cam.project(corners_world, width, height)
        top_left, top_right = c[0], c[1]
        u = top_left + (top_right - top_left) * (0.125 + 0.25 * col)
        err = target - u
        f = cam.world.camera_intrinsics(HAND_CAMERA, width, height)[0, 0]
        # Image x = -y_base and image y (down) = -x_base: the camera moving by +dx_base moves the
        # scene down in the image by f * dx / d, by +dy_base moves it right.
        p = p + np.r_[err[1], err[0], 0] * d / f
    q, _ = cam.solve_pose(q, p, _LOOK_DOWN, iterations=15)
    cam.world.set_qpos(q)
    h, w = cam.world.screen_size[1], cam.world.screen_size[0]
    cam.world.set_screen_texture(np.zeros((h, w, 3), np.uint8))
    dark = cam.world.render(HAND_CAMERA, width, height).astype(np.int16)
    cam.world.set_screen_texture(np.full((h, w, 3), 255, np.uint8))
    bright = cam.world.render(HAND_CAMERA, width, height).astype(np.int16)
    cam.world.set_screen_texture(np.ascontiguousarray(screen_rgb))
    rgb = cam.world.render(HAND_CAMERA, width, height)
    corners = cam.project(corners_world, width, height)
    hidden = ((bright - dark).sum(axis=2) < 60).astype(np.uint8) * 255  # the screen does not show
    ex = _v.BoardExtractor()
    cover = ex.extract_at(np.ascontiguousarray(np.repeat(hidden[..., None], 3, 2)), corners).cells
    view = View(camera_effects(np.ascontiguousarray(rgb[..., ::-1]), rng), board, corners)
    return view, cover.reshape(16, -1).mean(axis=1) / 255.0


def robustness(model: TileMLP, seed: int, threshold: float, n: int = 40, progress: bool = False) -> dict:
    """Figures for images with no board, a board cut off by the image border, glare on a tile and the
    stylus over tiles (hand-camera renders from seeds seed + 2 * 10**6, never trained on)."""
    ex = _v.BoardExtractor()
    rng = np.random.default_rng([seed, 2_000_001])
    res: dict = {}
    blank = [np.full((400, 640, 3), rng.integers(0, 256, 3), np.uint8) for _ in range(n)]
    noise = [rng.integers(0, 256, (400, 640, 3), dtype=np.uint8) for _ in range(n // 2)] + [
        np.clip(rng.normal(128, rng.uniform(5, 60), (400, 640, 3)), 0, 255).astype(np.uint8) for _ in range(n - n // 2)
    ]
    res["blank"] = {"images": n, "found": sum(ex.extract(i).found for i in blank)}
    res["noise"] = {"images": n, "found": sum(ex.extract(i).found for i in noise)}
    cam = HandCameraSource()
    cut = {"images": 0, "found": 0}
    glare = {"images": 0, "not_found": 0}
    glare_tile: dict = {}
    glare_all: dict = {}
    stylus = {"images": 0, "not_found": 0}
    stylus_covered: dict = {}
    stylus_all: dict = {}
    bar = _progress(n, "robustness", progress)
    for i in range(n):
        r = np.random.default_rng([seed + 2 * TEST_SEED_OFFSET, i])
        view = cam.view(random_board(r), r)
        img, c = view.image_bgr, view.corners
        # Cut off: keep 30-70 % of the board on one side.
        side = r.integers(4)
        frac = r.uniform(0.3, 0.7)
        x0, x1 = c[:, 0].min(), c[:, 0].max()
        y0, y1 = c[:, 1].min(), c[:, 1].max()
        h, w = img.shape[:2]
        if side == 0:
            crop = img[:, : int(x0 + frac * (x1 - x0))]
        elif side == 1:
            crop = img[:, int(x1 - frac * (x1 - x0)) :]
        elif side == 2:
            crop = img[: int(y0 + frac * (y1 - y0))]
        else:
            crop = img[int(y1 - frac * (y1 - y0)) :]
        cut["images"] += 1
        cut["found"] += bool(ex.extract(np.ascontiguousarray(crop)).found)
        # Glare: a bright blob over one cell.
        centres = cell_centres(c, ex.padding)
        k = r.integers(16)
        board_side = float(np.linalg.norm(c[1] - c[0]))
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        radius = r.uniform(0.06, 0.14) * board_side
        blob = r.uniform(150, 350) * np.exp(-((xx - centres[k, 0]) ** 2 + (yy - centres[k, 1]) ** 2) / (2 * radius**2))
        glared = np.clip(img.astype(np.float32) + blob[..., None], 0, 255).astype(np.uint8)
        glare["images"] += 1
        out = _read(model, ex, glared)
        if out is None:
            glare["not_found"] += 1
        else:
            mask = np.zeros(16, bool)
            mask[k] = True
            _add(glare_tile, _tile_outcomes(*out, view.board, threshold, mask))
            _add(glare_all, _tile_outcomes(*out, view.board, threshold))
        # The real stylus over the top row.
        sv, cover = stylus_view(cam, random_board(r), r)
        stylus["images"] += 1
        out = _read(model, ex, sv.image_bgr)
        if out is None:
            stylus["not_found"] += 1
        else:
            _add(stylus_covered, _tile_outcomes(*out, sv.board, threshold, cover > 0.02))
            _add(stylus_all, _tile_outcomes(*out, sv.board, threshold))
        bar.update(1)
    bar.close()
    res["cut_off"] = cut
    res["glare"] = {**glare, "glared_tile": glare_tile, "all_tiles": glare_all}
    res["stylus"] = {**stylus, "covered_tiles": stylus_covered, "all_tiles": stylus_all}
    return res


def save_confusion_png(confusion, path: Path, title: str) -> None:
    import matplotlib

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


def train(cfg: TrainConfig, out: Path, report_dir: Path) -> dict:
    from baxter2048.vision import CONFIDENCE_THRESHOLD

    torch.set_num_threads(cfg.threads)
    started = time.time()
    kind, source, test_source = resolve_source(cfg.source)
    extractor = _v.BoardExtractor()
    n_images = math.ceil(cfg.tiles / 16)
    rng = np.random.default_rng([cfg.seed, 7])
    bar = _progress(n_images, f"render+extract ({kind})", cfg.progress)
    tiles, stats = harvest_tiles(
        render_views(source, cfg.seed, n_images), extractor, rng, cfg.augment, cfg.outliers, progress=bar
    )
    bar.close()
    n_stylus = int(round(cfg.stylus_fraction * n_images)) if kind != "screen" else 0
    if n_stylus:
        cam = test_source if isinstance(test_source, HandCameraSource) else source.camera
        bar = _progress(n_stylus, "stylus views", cfg.progress)
        st_tiles, st_labels = harvest_stylus(cam, cfg.seed, n_stylus, extractor, rng, bar)
        bar.close()
        stats["stylus_views"] = n_stylus
        stats["stylus_outlier_tiles"] = int((st_labels == OUTLIER).sum())
    n_val = max(1, int(round(cfg.validation_fraction * n_images)))
    is_val = tiles.image_ids >= n_images - n_val
    train_set = TileSet(tiles.tiles[~is_val], tiles.labels[~is_val], tiles.image_ids[~is_val])
    if n_stylus:
        train_set = TileSet(
            np.concatenate([train_set.tiles, st_tiles]),
            np.concatenate([train_set.labels, st_labels]),
            np.concatenate([train_set.image_ids, np.full(len(st_labels), -1)]),
        )
    val_set = TileSet(tiles.tiles[is_val], tiles.labels[is_val], tiles.image_ids[is_val])
    data_seconds = time.time() - started
    model, history = fit(train_set, val_set, cfg)
    train_seconds = time.time() - started - data_seconds
    test = evaluate_views(
        model,
        extractor,
        render_views(test_source, cfg.seed + TEST_SEED_OFFSET, cfg.test_images, cfg.progress, "test render"),
        CONFIDENCE_THRESHOLD,
    )
    meta = {
        "seed": cfg.seed,
        "source": kind,
        "test_source": "camera" if isinstance(test_source, HandCameraSource) else "screen",
        "tiles_camera": int((tiles.labels >= 0).sum() // (cfg.augment + 1)),
        "tiles_train": int(len(train_set.tiles)),
        "tiles_val": int(len(val_set.tiles)),
        "outlier_tiles": stats["outlier_tiles"],
        "harvest": stats,
        "epochs": cfg.epochs,
        "history": history,
        "test_seed": cfg.seed + TEST_SEED_OFFSET,
        "test": {k: v for k, v in test.items() if k != "confusion"},
        "data_seconds": round(data_seconds, 1),
        "train_seconds": round(train_seconds, 1),
        "total_seconds": round(time.time() - started, 1),
        "torch_threads": cfg.threads,
    }
    save_checkpoint(model, out, meta)
    report_dir.mkdir(parents=True, exist_ok=True)
    save_confusion_png(
        test["confusion"],
        report_dir / "confusion_test.png",
        f"held-out {kind} images (seed {cfg.seed + TEST_SEED_OFFSET})",
    )
    (report_dir / "accuracy_test.md").write_text(accuracy_table(test["confusion"]) + "\n")
    (report_dir / "report.json").write_text(json.dumps({**meta, "confusion_test": test["confusion"]}, indent=1))
    return meta


def evaluate_all(
    model: TileMLP,
    seed: int,
    threshold: float,
    test_images: int,
    report_dir: Path | None,
    progress: bool = False,
    robustness_images: int = 40,
) -> dict:
    """Every figure of MODELS.md for one model: held-out hand-camera images (seeds seed + 10**6), the
    web2048 screenshots as they are and through 3 random camera warps, and robustness."""
    ex = _v.BoardExtractor()
    res: dict = {}
    cam = HandCameraSource()
    res["camera_test"] = evaluate_views(
        model, ex, render_views(cam, seed + TEST_SEED_OFFSET, test_images, progress, "test render"), threshold
    )
    if (WEB2048 / "labels.json").exists():
        res["web2048"] = evaluate_views(model, ex, web2048_views(), threshold)
        warped = [evaluate_views(model, ex, web2048_views(warped=True, seed=s), threshold) for s in range(3)]
        cm = np.sum([np.asarray(w["confusion"]) for w in warped], axis=0)
        merged = {k: sum(w[k] for w in warped) for k in ("images", "not_found", "tiles", "errors", "confident_errors")}
        merged["tile_accuracy"] = 1 - merged["errors"] / max(merged["tiles"], 1)
        merged["board_exact"] = float(np.mean([w["board_exact"] for w in warped]))
        merged["confident_error_rate"] = merged["confident_errors"] / max(merged["tiles"], 1)
        merged["uncertain_fraction"] = float(np.mean([w["uncertain_fraction"] for w in warped]))
        merged["threshold"] = threshold
        merged["confusion"] = cm.tolist()
        res["web2048_warped"] = merged
    res["robustness"] = robustness(model, seed, threshold, robustness_images, progress)
    if report_dir is not None:
        report_dir.mkdir(parents=True, exist_ok=True)
        for key in ("camera_test", "web2048", "web2048_warped"):
            if key in res:
                save_confusion_png(res[key]["confusion"], report_dir / f"confusion_{key}.png", key)
                (report_dir / f"accuracy_{key}.md").write_text(accuracy_table(res[key]["confusion"]) + "\n")
    return res


def summary(res: dict) -> str:
    lines = []
    for key in ("camera_test", "web2048", "web2048_warped"):
        if key in res:
            r = res[key]
            lines.append(
                f"{key:15s} tiles {r['tiles']:5d}  accuracy {r['tile_accuracy']:.4%}  board-exact "
                f"{r['board_exact']:.2%}  not found {r['not_found']}/{r['images']}  confident errors "
                f"{r['confident_errors']} ({r['confident_error_rate']:.4%})  uncertain {r['uncertain_fraction']:.2%}"
            )
    rb = res.get("robustness", {})
    for key, value in rb.items():
        lines.append(f"robustness {key:8s} {json.dumps(value)}")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# 6. the `baxter2048 train-digits` command
# ---------------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = TrainConfig()
    parser.add_argument("--seed", type=int, default=d.seed, help="seed of boards, poses, augmentation, init")
    parser.add_argument("--tiles", type=int, default=d.tiles, help="camera tiles to render before augmentation")
    parser.add_argument("--augment", type=int, default=d.augment, help="jittered copies per camera image")
    parser.add_argument("--epochs", type=int, default=d.epochs)
    parser.add_argument("--test-images", type=int, default=d.test_images, help="held-out images (unseen seeds)")
    parser.add_argument(
        "--source",
        choices=["auto", "camera", "screen", "mixed"],
        default=d.source,
        help="camera: MuJoCo hand camera; screen: display image + random homography; mixed: 3/4 camera, "
        "1/4 screen; auto: mixed for training and camera for testing when the world renders",
    )
    parser.add_argument("--out", default=str(DEFAULT_WEIGHTS), help="weights file")
    parser.add_argument("--report-dir", default="runs/digits", help="confusion matrix PNG, tables, report.json")
    parser.add_argument("--json", default=None, metavar="PATH", help="write the figures as JSON")
    parser.add_argument("--threads", type=int, default=d.threads, help="torch threads (1: the machine is shared)")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument(
        "--evaluate",
        metavar="WEIGHTS",
        default=None,
        help="do not train: measure every figure (held-out camera images, web2048, robustness) of WEIGHTS",
    )
    parser.add_argument("--robustness-images", type=int, default=40, help="images per robustness case")


def run(args) -> int:
    if args.evaluate:
        from baxter2048.vision import CONFIDENCE_THRESHOLD

        torch.set_num_threads(args.threads)
        model, meta = load_model(args.evaluate)
        started = time.time()
        res = evaluate_all(
            model,
            args.seed,
            CONFIDENCE_THRESHOLD,
            args.test_images,
            Path(args.report_dir),
            not args.no_progress,
            args.robustness_images,
        )
        res["seconds"] = round(time.time() - started, 1)
        res["weights"] = str(args.evaluate)
        res["trained_seed"] = meta.get("seed")
        print(summary(res))
        if args.json:
            Path(args.json).write_text(json.dumps(res, indent=1))
        return 0
    if args.tiles < 16:
        print("train-digits: --tiles must be at least 16 (one board)", file=sys.stderr)
        return 2
    cfg = TrainConfig(
        seed=args.seed,
        tiles=args.tiles,
        augment=args.augment,
        epochs=args.epochs,
        test_images=args.test_images,
        source=args.source,
        threads=args.threads,
        progress=not args.no_progress,
    )
    meta = train(cfg, Path(args.out), Path(args.report_dir))
    t = meta["test"]
    print(
        f"digits MLP ({meta['source']} images, seed {cfg.seed}): {meta['tiles_train']} training tiles, "
        f"{meta['total_seconds']:.0f} s; held-out (seed {meta['test_seed']}): tile accuracy "
        f"{t['tile_accuracy']:.4%}, board-exact {t['board_exact']:.2%}, "
        f"not found {t['not_found']}/{t['images']}, "
        f"confident errors {t['confident_errors']} (threshold {t['threshold']})"
    )
    print(f"weights: {args.out}; report: {args.report_dir}/")
    if args.json:
        Path(args.json).write_text(json.dumps(meta, indent=1))
    return 0
