"""Which way to move the hand camera so that a glare patch leaves what it hides.

The lamp mirrors in the glass at the point where the line from the camera to the lamp's mirror image
crosses it: moving the camera moves that point the same way on the glass (by h_lamp / (h_lamp +
h_camera) of the camera's move). A glare patch that hides cells, or whitens the grid so that the board
is not found, slides off them when the camera moves away from them, from the board's centre: these
give that direction in image pixels (Body.recapture_q, Localizer's calibration views take it).
"""

from __future__ import annotations

import cv2
import numpy as np

from baxter2048.vision import BoardReading


def away_from_unread(reading: BoardReading | None, threshold: float) -> np.ndarray | None:
    """Image px: from the board's centre to the centroid of the cells not yet read confidently (None:
    no board seen, or every cell read)."""
    if reading is None or not reading.found:
        return None
    cells = np.argwhere(reading.confidence < threshold)
    if len(cells) == 0:
        return None
    c = np.asarray(reading.corners, np.float64)  # TL TR BR BL
    u, v = (cells[:, 1].mean() + 0.5) / 4.0, (cells[:, 0].mean() + 0.5) / 4.0
    top, bottom = c[0] + u * (c[1] - c[0]), c[3] + u * (c[2] - c[3])
    return top + v * (bottom - top) - c.mean(axis=0)


def away_from_glare(rgb: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
    """Image px: from the centre of the board's quadrilateral `corners` (where the robot expects it)
    to the brightest spot inside it (a glare patch whitens the grid, and the board is not found)."""
    mask = np.zeros(rgb.shape[:2], np.uint8)
    cv2.fillConvexPoly(mask, np.rint(corners).astype(np.int32), 1)
    if not mask.any():
        return None
    luma = cv2.GaussianBlur(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY), (0, 0), 6.0)
    luma[mask == 0] = 0
    y, x = np.unravel_index(int(np.argmax(luma)), luma.shape)
    return np.array([x, y], np.float64) - np.asarray(corners, np.float64).mean(axis=0)


def clipped_fraction(rgb: np.ndarray, corners: np.ndarray, margin: float = 0.1) -> float:
    """The fraction of the board's quadrilateral (grown by `margin` of its size about its centre) whose
    pixels are clipped white in every channel: a glare patch on or at the board, which can pull the
    extractor's corners by pixels."""
    c = np.asarray(corners, np.float64)
    grown = c.mean(axis=0) + (1.0 + margin) * (c - c.mean(axis=0))
    mask = np.zeros(rgb.shape[:2], np.uint8)
    cv2.fillConvexPoly(mask, np.rint(grown).astype(np.int32), 1)
    inside = mask.astype(bool)
    if not inside.any():
        return 0.0
    clipped = np.asarray(rgb).min(axis=2) >= 250
    return float(clipped[inside].mean())
