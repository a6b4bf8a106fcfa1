"""`baxter2048 read IMAGE...`: the board read from screenshots or photos of the game.

Each image is loaded with OpenCV's Python module (cv2: PNG, JPEG, WebP, TIFF, ...; a photo turned
the way its EXIF orientation says) and read by `baxter2048.vision.read_board`. Printed per image: the
4x4 board with each cell's confidence, cells below the reader's threshold marked "?", or why no board
was found. Exit status 0 when a board was found in every image, 1 otherwise.
"""

from __future__ import annotations

import json
import sys

import numpy as np

MAX_SIDE = 2000  # larger photos are shrunk to this (the reader needs ~30 px a tile, a phone photo has 4000+)


def add_arguments(p) -> None:
    p.add_argument("images", nargs="+", metavar="IMAGE", help="screenshots or photos of the game")
    p.add_argument("--max-side", type=int, default=MAX_SIDE,
                   help=f"shrink larger images to this many pixels on their longer side (default {MAX_SIDE})")
    p.add_argument("--seed", type=int, default=0, help="accepted as by every command; reading draws nothing at random")
    p.add_argument("--json", metavar="PATH", help="write the readings as JSON (a list, one entry an image)")


def load_image(path: str, max_side: int = MAX_SIDE) -> np.ndarray:
    """H x W x 3 uint8 BGR, the image's longer side at most max_side; ValueError naming the file when
    it cannot be read as an image."""
    import cv2

    try:
        data = np.fromfile(path, np.uint8)
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror or e})") from e
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        raise ValueError(f"{path}: not an image OpenCV can decode")
    scale = max_side / max(image.shape[:2])
    if scale < 1:
        image = cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return image


def format_reading(reading) -> str:
    """The board, one row a line, each cell `value confidence` and "?" where it is not trusted."""
    if not reading.found:
        return f"  no board found: {reading.reason}"
    lines = []
    for r in range(4):
        mark = ["?" if u else " " for u in reading.uncertain[r]]
        cells = [f"{int(reading.values[r, c]):>6} {reading.confidence[r, c]:.2f}{mark[c]}" for c in range(4)]
        lines.append("  " + "  ".join(cells))
    n = int((~reading.uncertain).sum())
    lines.append(f"  {'confident' if reading.confident else 'not confident'}: {n} of 16 cells at or above "
                 f"{reading.threshold:.2f}")
    return "\n".join(lines)


def reading_json(path: str, reading) -> dict:
    return {"image": path, "found": bool(reading.found), "reason": reading.reason,
            "values": reading.values.tolist(), "confidence": np.round(reading.confidence, 4).tolist(),
            "confident": reading.confident, "threshold": reading.threshold}


def run(args) -> int:
    from baxter2048 import vision

    records, all_found = [], True
    for path in args.images:
        try:
            image = load_image(path, args.max_side)
        except ValueError as e:
            print(e, file=sys.stderr)
            records.append({"image": path, "found": False, "reason": str(e)})
            all_found = False
            continue
        reading = vision.read_board(image, "bgr")
        print(f"{path} ({image.shape[1]} x {image.shape[0]}):")
        print(format_reading(reading))
        records.append(reading_json(path, reading))
        all_found &= bool(reading.found)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(records, f, indent=1)
    return 0 if all_found else 1
