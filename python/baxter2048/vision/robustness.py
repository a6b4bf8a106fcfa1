"""Robustness figures of a tile model: images with no board, a board cut off by the image border,
glare on a tile and the real stylus over tiles (hand-camera renders from seeds never trained on)."""

from __future__ import annotations

import numpy as np

from baxter2048 import _core
from baxter2048.vision.hand_camera import HandCameraSource, stylus_view
from baxter2048.vision.harvest import cell_centres
from baxter2048.vision.reader import classify_extraction
from baxter2048.vision.tile_model import TileMLP
from baxter2048.vision.views import TEST_SEED_OFFSET, progress_bar, random_board

_v = _core.vision


def _read(model, extractor, image):
    e = extractor.extract(np.ascontiguousarray(image))
    if not e.found:
        return None
    return classify_extraction(model, e)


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


def _cut_off(img: np.ndarray, c: np.ndarray, r: np.random.Generator) -> np.ndarray:
    """The image cropped so that 30-70 % of the board (corners c) is kept, on a random side."""
    side = r.integers(4)
    frac = r.uniform(0.3, 0.7)
    x0, x1 = c[:, 0].min(), c[:, 0].max()
    y0, y1 = c[:, 1].min(), c[:, 1].max()
    if side == 0:
        return img[:, : int(x0 + frac * (x1 - x0))]
    if side == 1:
        return img[:, int(x1 - frac * (x1 - x0)) :]
    if side == 2:
        return img[: int(y0 + frac * (y1 - y0))]
    return img[int(y1 - frac * (y1 - y0)) :]


def robustness(model: TileMLP, seed: int, threshold: float, n: int = 40, progress: bool = False) -> dict:
    """Figures for images with no board, a board cut off by the image border, glare on a tile and the
    stylus over tiles (hand-camera renders from seeds seed + 2 * TEST_SEED_OFFSET, never trained on)."""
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
    bar = progress_bar(n, "robustness", progress)
    for i in range(n):
        r = np.random.default_rng([seed + 2 * TEST_SEED_OFFSET, i])
        view = cam.view(random_board(r), r)
        img, c = view.image_bgr, view.corners
        h, w = img.shape[:2]
        cut["images"] += 1
        cut["found"] += bool(ex.extract(np.ascontiguousarray(_cut_off(img, c, r))).found)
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
