"""The hand camera's exposure, set by the robot: spot metering on the board's gaps.

The camera's auto-exposure meters the whole frame, mostly the table around the phone: under a bright
or dim room, a bright or dim screen, a colour cast, it leaves the phone's white page clipped or dark,
and the reader's empty cells (a pale grey on the board's background) wash out. A real camera has an
exposure-compensation control (Baxter's hand cameras: exposure and gain); the robot sets it from what
it sees, as a photographer spot-meters: the board's gaps (the grid between the cells, one colour
whatever the tiles) should be as bright as the robot's nominal camera sees them.

`ExposureControl.update(rgb, reading)` measures the gaps of a found board (the median linear
luminance of points along the gaps' centre lines, taken through the board's quadrilateral: a glare
patch or a tile's edge moves the median little) and, when they lie more than `tolerance_ev` off the
target on the bright side, sets the camera's compensation so that they meet it; the caller then
captures again. Only a board too bright is corrected: clipping whites out the empty cells, which no
classifier reads back, while a dim board keeps its contrast. Brightening to the target as well was
measured worse (100 `hard` worlds at the viewing pose: boards read confidently 0.80 against 0.83 left
alone). Darkening only made the first reading of the 4 `hard` worlds of a 40-game run that had failed
there with every empty cell uncertain (0.6-0.7 EV too bright) confident at the second capture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from baxter2048 import display

# Median linear luminance (Rec. 709) of the gaps' centre lines in the nominal world at the viewing
# pose: the robot's own camera and light as calibrated (sim.World() with no reality; 0.4299
# over boards of every tile, tests/python/test_exposure.py measures it).
GAP_LUMA_NOMINAL = 0.430


@dataclass
class ExposureSettings:
    target_luma: float = GAP_LUMA_NOMINAL
    tolerance_ev: float = 0.25   # within this of the target: leave the exposure (the reader was trained
    #                              under auto-exposure errors of +-0.7 EV; a quarter of that is noise)
    brighten: bool = False       # also brighten a dim board (measured worse; see the module doc)
    max_ev: float = 3.0          # the compensation the robot may set, either way
    samples_per_line: int = 24   # points along each of the 10 gap lines


def _srgb_to_linear(v: np.ndarray) -> np.ndarray:
    v = v / 255.0
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


_LINEAR = _srgb_to_linear(np.arange(256, dtype=np.float64))  # of each 8-bit level: a lookup, the same numbers


def gap_points(layout: display.Layout = display.LAYOUT, per_line: int = 24) -> np.ndarray:
    """N x 2 points of the gaps' centre lines in board coordinates ([0, 1]^2, x right, y down): the
    five vertical and five horizontal gaps, each sampled along the cells' spans (the crossings left
    out, where a line would count twice)."""
    b, c, g = layout.board_size, layout.cell_size, layout.gap
    lines = [(k * (c + g) + g / 2) / b for k in range(5)]
    along = np.concatenate([(g + j * (c + g) + (np.arange(per_line // 4) + 0.5) * c / (per_line // 4)) / b
                            for j in range(4)])
    pts = [(u, v) for u in lines for v in along] + [(v, u) for u in lines for v in along]
    return np.asarray(pts, np.float32)


class ExposureControl:
    """The robot's exposure compensation for one game. `camera`: the world's hand camera control
    (sim.World: exposure_ev and set_exposure_ev, a setting of the camera, not the world's truth)."""

    def __init__(self, camera, settings: ExposureSettings | None = None, layout: display.Layout = display.LAYOUT):
        self.camera = camera
        self.settings = settings or ExposureSettings()
        self._unit = gap_points(layout, self.settings.samples_per_line)
        self.adjustments = 0

    def meter(self, rgb: np.ndarray, corners: np.ndarray) -> float:
        """Median linear luminance of the gap lines of the board at `corners` (4 x 2, TL TR BR BL) in
        an H x W x 3 uint8 RGB image."""
        unit = np.float32([[0, 0], [1, 0], [1, 1], [0, 1]])
        h = cv2.getPerspectiveTransform(unit, np.asarray(corners, np.float32))
        p = cv2.perspectiveTransform(self._unit[None], h)[0]
        x = np.clip(np.rint(p[:, 0]).astype(int), 0, rgb.shape[1] - 1)
        y = np.clip(np.rint(p[:, 1]).astype(int), 0, rgb.shape[0] - 1)
        lin = _LINEAR[rgb[y, x]]
        return float(np.median(lin @ np.array([0.2126, 0.7152, 0.0722])))

    def error_ev(self, rgb: np.ndarray, corners: np.ndarray) -> float:
        """EV to add for the gaps to meet the target (positive: the picture is too dark)."""
        luma = max(self.meter(rgb, corners), 1e-4)
        return math.log2(self.settings.target_luma / luma)

    def update(self, rgb: np.ndarray, reading) -> bool:
        """Meters a found reading's board and sets the compensation when it is off by more than the
        tolerance (and the limit leaves room); True when it changed (capture again)."""
        if not reading.found:
            return False
        s = self.settings
        err = self.error_ev(rgb, reading.corners)
        if abs(err) <= s.tolerance_ev or (err > 0 and not s.brighten):
            return False
        ev = float(np.clip(self.camera.exposure_ev + err, -s.max_ev, s.max_ev))
        if abs(ev - self.camera.exposure_ev) < 1e-3:
            return False
        self.camera.set_exposure_ev(ev)
        self.adjustments += 1
        return True
