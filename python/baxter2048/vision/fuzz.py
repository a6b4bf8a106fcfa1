"""The reader against images it was not made for: random images (noise, flat colours, stripes, random
quadrilaterals, odd sizes) and board images seen transposed, rotated or mirrored, plain or through a
drawn reality's optics. The reader may say "not found" or "not confident"; it must never crash and
never be confidently wrong.

A transformed board image is an upright view of the transformed board only where every glyph looks
the same under the transform (an 8 mirrored left to right), so a confident reading must equal the
transformed board; any other confident reading is a confident error.

    python -m baxter2048.vision.fuzz --random 10000 --transformed 2000 --seed 0 --json runs/fuzz.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from baxter2048.vision.hand_camera import HandCameraSource
from baxter2048.vision.reader import BoardReader
from baxter2048.vision.reality_camera import RealityScreenSource
from baxter2048.vision.screen_camera import ScreenCameraSource
from baxter2048.vision.viewing_pose import play_board
from baxter2048.vision.views import random_board

TRANSFORMS = ("rot90", "rot180", "rot270", "transpose", "anti-transpose", "mirror left-right", "mirror top-bottom")


def transform(array: np.ndarray, op: int) -> np.ndarray:
    """An image (H x W x C) or a board (4 x 4) under TRANSFORMS[op - 1] of its first two axes."""
    a = np.asarray(array)
    if op <= 3:
        out = np.rot90(a, op, axes=(0, 1))
    elif op == 4:
        out = np.swapaxes(a, 0, 1)
    elif op == 5:
        out = np.swapaxes(np.rot90(a, 2, axes=(0, 1)), 0, 1)
    elif op == 6:
        out = a[:, ::-1]
    elif op == 7:
        out = a[::-1]
    else:
        raise ValueError(f"transform: op {op} is not one of 1..{len(TRANSFORMS)}")
    return np.ascontiguousarray(out)


def random_image(rng: np.random.Generator) -> np.ndarray:
    """An image that holds no 2048 board: noise, a flat colour, stripes, checkers, random filled
    quadrilaterals and lines, at random sizes from 1 x 1 to 900 x 900 and random channel layouts."""
    h, w = (int(v) for v in rng.integers(1, 900, size=2))
    if rng.random() < 0.1:
        h, w = (int(v) for v in rng.integers(1, 40, size=2))
    kind = int(rng.integers(5))
    if kind == 0:
        img = rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8)
    elif kind == 1:
        img = np.empty((h, w, 3), np.uint8)
        img[:] = rng.integers(0, 256, size=3, dtype=np.uint8)
    elif kind == 2:
        period, vertical = int(rng.integers(2, 80)), rng.random() < 0.5
        level = ((np.arange(w if vertical else h) // period % 2) * int(rng.integers(30, 256))).astype(np.uint8)
        img = np.empty((h, w, 3), np.uint8)
        img[:] = level[None, :, None] if vertical else level[:, None, None]
    elif kind == 3:
        period = int(rng.integers(4, 120))
        yy, xx = np.mgrid[0:h, 0:w]
        img = np.repeat((((yy // period + xx // period) % 2) * 200 + 30).astype(np.uint8)[..., None], 3, axis=2)
    else:
        img = np.full((h, w, 3), rng.integers(0, 256, size=3), np.uint8)
        for _ in range(int(rng.integers(1, 12))):
            x0, x1 = np.sort(rng.integers(0, w, size=2))
            y0, y1 = np.sort(rng.integers(0, h, size=2))
            img[y0:y1 + 1, x0:x1 + 1] = rng.integers(0, 256, size=3)
    return img


def opening_board(rng: np.random.Generator) -> np.ndarray:
    """A board of a game's first moves: 2 to 6 tiles, each a 2 (or a 4, one time in five)."""
    board = np.zeros(16, np.int64)
    cells = rng.choice(16, size=int(rng.integers(2, 7)), replace=False)
    board[cells] = np.where(rng.random(len(cells)) < 0.8, 2, 4)
    return board.reshape(4, 4)


def run_fuzz(random_images: int = 10000, transformed_images: int = 2000, seed: int = 0,
             reader: BoardReader | None = None, progress: bool = False) -> dict:
    """Counts over both sets: reads, crashes (any exception but the ValueError of a malformed image),
    boards found, confident readings and confident errors, with a few examples of each failure."""
    from tqdm import tqdm

    reader = reader or BoardReader()
    rng = np.random.default_rng([seed, 0])
    out = {"random": {"images": 0, "crashes": 0, "value_errors": 0, "found": 0, "confident": 0},
           "transformed": {"images": 0, "crashes": 0, "found": 0, "confident": 0, "confident_right": 0,
                           "confident_errors": 0, "by_transform": {t: 0 for t in TRANSFORMS}},
           "examples": []}
    t0 = time.perf_counter()
    r = out["random"]
    for i in tqdm(range(random_images), desc="random images", disable=not progress):
        img = random_image(rng)
        channels = "rgb" if rng.random() < 0.5 else "bgr"
        r["images"] += 1
        try:
            reading = reader.read(img, channels)
        except ValueError:
            r["value_errors"] += 1
            continue
        except Exception as exc:  # noqa: BLE001 - what the fuzz counts
            r["crashes"] += 1
            out["examples"].append(f"random image {i} ({img.shape}): {type(exc).__name__}: {exc}")
            continue
        r["found"] += int(reading.found)
        r["confident"] += int(reading.confident)
        if reading.confident:
            out["examples"].append(f"random image {i} ({img.shape}) read confidently: {reading.values.tolist()}")
    t = out["transformed"]
    # Boards of an opening (a few 2s and 4s), of random play, and uniform (few distinct tiles make the
    # boards a whole reading can be confident of); views from the hand camera in the MuJoCo world,
    # the screen through a homography, and the screen through a drawn nominal or hard camera and light.
    sources = (HandCameraSource(), ScreenCameraSource(), RealityScreenSource())
    for i in tqdm(range(transformed_images), desc="transformed boards", disable=not progress):
        board = (opening_board, play_board, random_board)[i % 3](rng)
        view = sources[(i // 3) % 3].view(board, rng)
        op = int(rng.integers(1, len(TRANSFORMS) + 1))
        img = transform(view.image_bgr, op)
        expected = transform(view.board, op)
        t["images"] += 1
        try:
            reading = reader.read(img)
        except Exception as exc:  # noqa: BLE001
            t["crashes"] += 1
            out["examples"].append(f"board {i} {TRANSFORMS[op - 1]}: {type(exc).__name__}: {exc}")
            continue
        t["found"] += int(reading.found)
        if not reading.confident:
            continue
        t["confident"] += 1
        if np.array_equal(reading.values, expected):
            t["confident_right"] += 1
        else:
            t["confident_errors"] += 1
            t["by_transform"][TRANSFORMS[op - 1]] += 1
            if len(out["examples"]) < 20:
                out["examples"].append(f"board {i} {TRANSFORMS[op - 1]}: read {reading.values.tolist()}, "
                                       f"the image shows {expected.tolist()}")
    out["seconds"] = time.perf_counter() - t0
    out["confident_errors"] = r["confident"] + t["confident_errors"]
    out["crashes"] = r["crashes"] + t["crashes"]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m baxter2048.vision.fuzz", description=__doc__.split("\n\n")[0])
    p.add_argument("--random", type=int, default=10000, help="random images (default 10000)")
    p.add_argument("--transformed", type=int, default=2000, help="transformed board images (default 2000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--weights", default=None, help="tile classifier weights (default: the shipped ones)")
    p.add_argument("--json", default=None, help="write the counts here")
    a = p.parse_args(argv)
    from baxter2048 import progress

    progress.configure()
    if a.random < 0 or a.transformed < 0:
        p.error("--random and --transformed count images: 0 or more")
    out = run_fuzz(a.random, a.transformed, a.seed, BoardReader(a.weights) if a.weights else None, progress=True)
    print(json.dumps({k: v for k, v in out.items() if k != "examples"}, indent=1))
    for e in out["examples"][:10]:
        print("  " + e)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0 if out["confident_errors"] == 0 and out["crashes"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
