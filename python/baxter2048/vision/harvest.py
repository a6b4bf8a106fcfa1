"""Labelled tiles from camera views: the C++ extractor's own detection (as at run time), augmented
copies cut at jittered corners (small rotations, shifts, scales), and "outlier" tiles -- a stylus-like
bar or glare over a cell, a grid cut half a cell off, the real stylus over the top row -- labelled
OUTLIER, to be trained toward the uniform distribution so that they read as low confidence (outlier
exposure): the robot then looks again instead of acting on a guess; so are cells washed out by
glare, and cells seen transposed, rotated or mirrored whose glyph is then no number (an image handed
over transposed must not read confidently). A tile's training input is tile_model.features (the
tile and how much of its cell is near the clip level)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baxter2048 import _core
from baxter2048.vision.hand_camera import stylus_view
from baxter2048.vision.screen_camera import apply_homography
from baxter2048.vision.tile_model import CLASS_INDEX, CLASS_VALUES, INPUTS, bright_fractions, class_indices, features
from baxter2048.vision.views import random_board

_v = _core.vision

OUTLIER = -1  # label of a tile trained toward the uniform distribution
EMPTY = CLASS_INDEX[0]
# The fraction of drawn occluders that are glare blobs (the rest: stylus-like bars). The drawn
# camera and light of the reality views bring their own glare, labelled with the truth; a blob drawn
# over a cell and called an outlier teaches the reader to doubt every bright cell, read or not.
GLARE_OCCLUDERS = 0.0
WASHED_BRIGHT = 0.9  # fraction of a cell's pixels near the clip level
WASHED_RMS = 0.1  # RMS of a normalised tile with nothing in it (an empty cell's noise: 0.02-0.08)
# The glyphs that a reader would still read as themselves under a symmetry (`dihedral`'s op): tile
# value -> ops. Only the 8 is (nearly) its own mirror image left to right, in Clear Sans as display and
# the web game draw it; every other numbered cell seen under a symmetry shows no number.
SYMMETRIC_GLYPHS = {8: (6,)}


def dihedral(tile: np.ndarray, op: int) -> np.ndarray:
    """One of the square's 8 symmetries of an S x S tile: op 0 the identity, 1-3 rotations by 90, 180
    and 270 degrees, 4 the transpose, 5 the anti-transpose, 6 left-right, 7 top-bottom mirrors."""
    if op < 4:
        return np.rot90(tile, op)
    return (tile.T, np.rot90(tile, 2).T, tile[:, ::-1], tile[::-1, :])[op - 4]


def transformed_outliers(tiles: np.ndarray, cells: np.ndarray, labels: np.ndarray, rng: np.random.Generator,
                         count: int) -> tuple[np.ndarray, np.ndarray]:
    """(features, labels) of up to `count` numbered cells seen under one random non-identity symmetry
    (the normalisation is a Gaussian's local mean and contrast, isotropic: transforming the normalised
    tile is transforming the cell): OUTLIER, or the cell's own label where its glyph is symmetric
    under it (SYMMETRIC_GLYPHS)."""
    side = int(round(math.sqrt(np.asarray(tiles).reshape(len(tiles), -1).shape[1])))
    t = np.asarray(tiles, np.float32).reshape(len(tiles), side, side)
    op = int(rng.integers(1, 8))
    xs, ys = [], []
    for i in rng.permutation(len(t)):
        if labels[i] == EMPTY or labels[i] == OUTLIER:
            continue
        symmetric = op in SYMMETRIC_GLYPHS.get(int(CLASS_VALUES[labels[i]]), ())
        xs.append(features(np.ascontiguousarray(dihedral(t[i], op))[None], np.asarray(cells)[i : i + 1]))
        ys.append(int(labels[i]) if symmetric else OUTLIER)
        if len(xs) >= count:
            break
    if not xs:
        return np.zeros((0, INPUTS), np.float32), np.zeros(0, np.int64)
    return np.concatenate(xs), np.asarray(ys, np.int64)


@dataclass
class TileSet:
    tiles: np.ndarray  # N x INPUTS float32: the classifier's input of each tile (tile_model.features)
    labels: np.ndarray  # N int64 class index, or OUTLIER
    image_ids: np.ndarray  # N int64: which image a tile came from (for splits)


def washed_out(tiles: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """N bool: cells glare has washed out -- nearly every pixel near the clip level (WASHED_BRIGHT of
    them at or above BRIGHT_LEVELS[0]) and nothing left in the normalised tile (RMS below WASHED_RMS).
    Whatever they held, they show nothing: trained toward the uniform distribution, like an occluded
    cell. (Empty cells wash out first, being lighter than most tiles: with their own label the reader
    learned to call a white cell empty.)"""
    t = np.asarray(tiles, np.float32).reshape(len(tiles), -1)
    flat = np.sqrt((t**2).mean(axis=1)) < WASHED_RMS
    return flat & (bright_fractions(cells)[:, 0] >= WASHED_BRIGHT)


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


def draw_occluder(image: np.ndarray, centre, board_side: float, rng: np.random.Generator, kind: str):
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


def harvest_tiles(
    views,
    extractor,
    rng: np.random.Generator,
    augment: int = 5,
    outliers_per_image: float = 1.0,
    progress=None,
    glare_fraction: float = GLARE_OCCLUDERS,
    transformed_per_image: int = 4,
) -> tuple[TileSet, dict]:
    """Tiles from camera views: the extractor's own detection (as at run time) plus `augment` copies
    cut at jittered corners, plus outlier tiles (occluders, glare, a grid half a cell off) and up to
    `transformed_per_image` numbered cells under one random symmetry (`transformed_outliers`).
    Returns the set and counts (images where the board was not found, or found in the wrong place,
    are counted and skipped)."""
    tiles, labels, ids = [], [], []  # ids: the index of the image each tile came from
    stats = {"images": 0, "not_found": 0, "misplaced": 0, "outlier_tiles": 0, "washed_out": 0, "transformed": 0}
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
        y = class_indices(view.board)
        for cut in [e] + [extractor.extract_at(image, jitter_corners(e.corners, rng)) for _ in range(augment)]:
            washed = washed_out(cut.tiles, cut.cells)
            tiles.append(features(cut.tiles, cut.cells))
            labels.append(np.where(washed, OUTLIER, y))
            stats["washed_out"] += int(washed.sum())
        if transformed_per_image > 0:
            x, t_labels = transformed_outliers(e.tiles, e.cells, labels[first], rng, transformed_per_image)
            tiles.append(x)
            labels.append(t_labels)
            stats["transformed"] += int((t_labels == OUTLIER).sum())
        # Outliers: occluders or glare over cells; cells covered a lot -> OUTLIER, barely -> their
        # label, in between -> left out (ambiguous).
        k = int(outliers_per_image) + (rng.random() < outliers_per_image % 1)
        centres = cell_centres(e.corners, padding)
        for _ in range(k):
            kind = "bar" if rng.random() >= glare_fraction else "glare"
            occluded, mask = draw_occluder(image, centres[rng.integers(16)], side, rng, kind)
            o = extractor.extract_at(occluded, jitter_corners(e.corners, rng, 0.5))
            m = extractor.extract_at(np.ascontiguousarray(np.repeat(mask[..., None], 3, axis=2)), e.corners)
            cover = m.cells.reshape(16, -1).mean(axis=1) / 255.0
            x, near_clip = features(o.tiles, o.cells), bright_fractions(o.cells)[:, 0]
            for i in range(16):
                if kind == "glare" and cover[i] > 0.01 and near_clip[i] < 0.1:
                    # Glare that nears the clip level nowhere hides nothing (the local mean takes
                    # its ramp away): the cell keeps its label.
                    tiles.append(x[i : i + 1])
                    labels.append(y[i : i + 1])
                elif kind == "glare" and y[i] == EMPTY and cover[i] > 0.01:
                    pass  # an empty cell under clipping glare could as well have hidden a number: left out
                elif cover[i] > 0.2:
                    tiles.append(x[i : i + 1])
                    labels.append(np.array([OUTLIER]))
                    stats["outlier_tiles"] += 1
                elif cover[i] < 0.01:
                    tiles.append(x[i : i + 1])
                    labels.append(y[i : i + 1])
        # A grid cut half a cell off: every cell straddles two -> outliers.
        if rng.random() < 0.3 * outliers_per_image:
            c = np.asarray(e.corners, np.float64)
            step = (c[1] - c[0]) if rng.random() < 0.5 else (c[3] - c[0])
            shifted = (c + step * rng.choice([-1, 1]) * rng.uniform(0.09, 0.14)).astype(np.float32)
            s = extractor.extract_at(image, shifted)
            tiles.append(features(s.tiles, s.cells))
            labels.append(np.full(16, OUTLIER))
            stats["outlier_tiles"] += 16
        ids.extend([n] * sum(len(y_) for y_ in labels[first:]))
    ts = TileSet(
        np.concatenate(tiles).astype(np.float32) if tiles else np.zeros((0, INPUTS), np.float32),
        np.concatenate(labels).astype(np.int64) if labels else np.zeros(0, np.int64),
        np.asarray(ids, np.int64),
    )
    return ts, stats


def stylus_views(cam, seed: int, count: int, start: int = 0):
    """Views i = start .. start + count - 1 with the real stylus over the board's top row
    (stylus_view), each with its per-cell stylus coverage; view i uses the generator seeded
    (seed, 500_000 + i), so any one can be rendered again alone (elsewhere, by another worker)."""
    for i in range(start, start + count):
        yield stylus_view_at(cam, seed, i)


def stylus_view_at(cam, seed: int, i: int):
    r = np.random.default_rng([seed, 500_000 + i])
    return stylus_view(cam, random_board(r), r)


def harvest_stylus(cam, seed: int, count: int, extractor, rng: np.random.Generator, progress=None):
    """Tiles from hand-camera views with the real stylus over the board's top row (stylus_views):
    see harvest_stylus_views."""
    return harvest_stylus_views(stylus_views(cam, seed, count), extractor, rng, progress)


def harvest_stylus_views(views, extractor, rng: np.random.Generator, progress=None):
    """Tiles from (view, per-cell stylus coverage) pairs: detected as at run time; cells the stylus
    covers by more than 10 % are outliers, cells it does not touch keep their label, the few in
    between are left out."""
    tiles, labels = [], []
    for view, cover in views:
        e = extractor.extract(view.image_bgr)
        if progress is not None:
            progress.update(1)
        if not e.found or np.abs(e.corners - view.corners).max() > 0.03 * np.linalg.norm(
            view.corners[1] - view.corners[0]
        ):
            continue
        y = np.where(cover > 0.1, OUTLIER, class_indices(view.board))
        keep = (cover > 0.1) | (cover < 0.005)
        for cut in (e, extractor.extract_at(view.image_bgr, jitter_corners(e.corners, rng, 0.5))):
            tiles.append(features(cut.tiles, cut.cells)[keep])
            labels.append(np.where(washed_out(cut.tiles, cut.cells), OUTLIER, y)[keep])
    if not tiles:
        return np.zeros((0, INPUTS), np.float32), np.zeros(0, np.int64)
    return np.concatenate(tiles).astype(np.float32), np.concatenate(labels)
