"""Reading the 2048 board from a camera image, and the tile classifier behind it.

    from baxter2048 import vision
    reading = vision.read_board(image)          # HxWx3 uint8, BGR (OpenCV's order, the default)
    reading = vision.read_board(rgb, "rgb")     # or RGB (what the simulator renders)
    if reading.found and reading.confident:
        board = reading.values                  # 4x4 int64, 0 = empty, row 0 at the top

Modules, along the data flow:
  tile_model    classes, the MLP and its input (features), checkpoints, predict, CONFIDENCE_THRESHOLD
  reader        BoardReading, BoardReader, read_board (C++ extractor + MLP)
  views         a View (image + truth), random boards, the seeds of training and test images
  screen_camera the phone screen (display, in a drawn style) through a random camera-like homography;
                web2048 views
  hand_camera   the MuJoCo hand camera at random poses around the viewing pose; the stylus in view
  reality_camera  both of them through a drawn nominal/hard camera and light (reality, camera_optics)
  sources       choosing among the sources (camera, screen, mixed, reality, auto)
  viewing_pose  the reader alone at the robot's viewing pose under a reality level (bench vision)
  harvest       labelled tiles from views: augmentation and outlier tiles
  evaluation    scores of a model on views; every figure of MODELS.md (evaluate_all)
  robustness    no board, a board cut off, glare, the stylus over tiles
  fuzz          random images and transformed board images: never a crash, never confidently wrong
  confusion     the confusion-matrix plot and the per-class accuracy table
  train         fitting the MLP and the `baxter2048 train-digits` command

Only the reader and the model are imported here; the training modules load on demand.
"""

from baxter2048 import _core
from baxter2048.vision.reader import BoardReader, BoardReading, default_reader, read_board
from baxter2048.vision.tile_model import CLASSES, CONFIDENCE_THRESHOLD

_v = _core.vision
ExtractorOptions = _v.ExtractorOptions
BoardExtractor = _v.BoardExtractor

# Image utilities from the C++ core (Python does not import cv2).
perspective_transform = _v.perspective_transform
warp_perspective = _v.warp_perspective
gaussian_blur = _v.gaussian_blur
resize = _v.resize
load_bgr = _v.load_bgr

__all__ = [
    "CLASSES",
    "CONFIDENCE_THRESHOLD",
    "BoardExtractor",
    "BoardReader",
    "BoardReading",
    "ExtractorOptions",
    "default_reader",
    "gaussian_blur",
    "load_bgr",
    "perspective_transform",
    "read_board",
    "resize",
    "warp_perspective",
]
