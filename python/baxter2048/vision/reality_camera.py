"""Images under the world's reality distribution: a drawn camera and light (reality.Reality.sample at
`nominal` or `hard`, applied by camera_optics.CameraModel and the C++ CameraOptics) on the hand
camera's renders and on flat screen images put into a camera frame.

The hand camera's views come from the world under the drawn reality (the phone placed, the camera
at its true mount); the camera poses are the robot's: solved on its own model for a pose over where
the phone lies. True board corners are carried through the optics (CameraOptics.project), so the
harvest can check where the extractor found the board.
"""

from __future__ import annotations

import math

import numpy as np

from baxter2048 import _core, sim
from baxter2048.camera_optics import CameraModel
from baxter2048.reality import Reality
from baxter2048.vision.hand_camera import HAND_CAMERA, HandCameraSource, project
from baxter2048.vision.screen_camera import apply_homography, random_camera_homography, render_screen, web2048_views
from baxter2048.vision.views import View

_v = _core.vision

LEVELS = ("nominal", "hard")
# At the viewing pose (640 x 400) the board is 133 px wide and the focal length is 403.8 px; the glass
# shows the board 56 mm wide (280 CSS px of 0.2 mm). A flat image of a board gets a camera of the same
# focal length per board width, so that the drawn distortion, principal point and arm shake bend and
# blur its board as they would the robot's view, and the glare patch covers as much of it.
BOARD_AT_VIEW_PX = 133.0
FOCAL_PER_BOARD = 403.8 / BOARD_AT_VIEW_PX
BOARD_SIDE_MM = 56.0
# Flat images put into a camera frame lie on a table-like background, so that the auto-exposure
# meters a frame like the robot's (the table's colour in the scene, varied).
TABLE_BGR = (92.0, 120.0, 150.0)


def draw_reality(rng: np.random.Generator, levels=LEVELS) -> Reality:
    """One reality of a level drawn from `levels`, from a seed drawn from rng."""
    level = levels[int(rng.integers(len(levels)))]
    return Reality.sample(level, int(rng.integers(0, 2**31 - 1)))


def _intrinsics(width: int, height: int, focal: float) -> np.ndarray:
    """A pinhole render's K (the simulator's convention: principal point at the image centre)."""
    return np.array([[focal, 0.0, width / 2.0], [0.0, focal, height / 2.0], [0.0, 0.0, 1.0]])


class _Optics:
    """One C++ CameraOptics per render size of the hand camera (whose K is fixed per size)."""

    def __init__(self):
        self._by_size: dict[tuple[int, int], object] = {}

    def get(self, k_opencv: np.ndarray, size: tuple[int, int]):
        key = (int(size[0]), int(size[1]))
        if key not in self._by_size:
            self._by_size[key] = _v.CameraOptics(np.asarray(k_opencv, np.float64), key[0], key[1])
        return self._by_size[key]


def screen_pose(frame) -> np.ndarray:
    """4x4 pose of a sim.ScreenFrame: its right, up and normal axes, its centre."""
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = frame.right, frame.up, frame.normal, frame.center
    return t


def camera_over_phone(cam: HandCameraSource, world: sim.World, position, rotation):
    """The arm's joints for a camera pose given over the phone at its nominal spot, carried to where
    the phone of `world` lies (its true placement), solved on the robot's own model (the believed
    camera mount): a few chained IK solves. Returns (q, converged)."""
    move = screen_pose(world.core.screen_frame) @ np.linalg.inv(screen_pose(cam.screen))
    p = move[:3, :3] @ np.asarray(position) + move[:3, 3]
    r = move[:3, :3] @ np.asarray(rotation)
    q = cam.q_view
    for _ in range(4):
        result = cam.ik.solve_pose(p, r, np.asarray(q, np.float64))
        q = np.asarray(result.q)
        if result.converged:
            break
    return q, bool(result.converged)


class RealityHandCameraSource:
    """The world under a reality drawn per view (sim.World(reality=...): the phone at its drawn
    offset, yaw and tilt, the camera at its true mount, the drawn ambient light and screen brightness)
    seen by the hand camera from a random pose around the viewing pose over where the phone lies
    (HandCameraSource.random_target, carried to the phone, solved on the robot's own model), through
    the drawn camera and light (camera_optics.CameraModel; the arm at rest: no motion blur beyond
    the shake)."""

    def __init__(self, camera: HandCameraSource | None = None, levels=LEVELS):
        self.camera = camera if camera is not None else HandCameraSource()
        self.levels = tuple(levels)
        self._optics = _Optics()

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        cam = self.camera
        reality = draw_reality(rng, self.levels)
        world = sim.World(reality=reality)
        screen_rgb, corners_px = render_screen(board, rng)
        position, rotation, (width, height) = cam.random_target(rng)
        q, _ = camera_over_phone(cam, world, position, rotation)
        world.set_qpos(q)
        world.set_screen(screen_rgb)
        core = world.core
        render = core.render(HAND_CAMERA, width, height)
        corners = project(core, core.screen_frame.pixel_to_world(np.asarray(corners_px, np.float64)), width, height)
        model = CameraModel(reality, core.camera_intrinsics(HAND_CAMERA, width, height), (width, height))
        rgb = model.see(render, camera_pose=core.camera_pose(HAND_CAMERA), screen=core.screen_frame)
        optics = self._optics.get(model.k, (width, height))
        corners = optics.project(np.asarray(corners, np.float64), model.last_settings).astype(np.float32)
        return View(np.ascontiguousarray(rgb[..., ::-1]), board, corners)


def optics_on_flat(image_bgr: np.ndarray, corners: np.ndarray, reality: Reality,
                   rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A flat image of a board (corners 4x2 in it), at its own size, through the reality's camera and
    light as if it were the robot's view of the board (FOCAL_PER_BOARD): the drawn intrinsics error
    and distortion, light level and colour, a glare patch of the drawn strength and size at a random
    spot over the board (a flat image has no lamp to mirror; 7 times in 10 where glare is drawn),
    the arm's shake, auto-exposure and sensor noise. Returns (BGR image, true board corners in it)."""
    image = np.ascontiguousarray(image_bgr)
    height, width = image.shape[:2]
    c = np.asarray(corners, np.float64)
    board_px = float(np.mean([np.linalg.norm(c[1] - c[0]), np.linalg.norm(c[2] - c[1])]))
    scale = board_px / BOARD_AT_VIEW_PX
    model = CameraModel(reality, _intrinsics(width, height, FOCAL_PER_BOARD * board_px), (width, height))
    length = rng.uniform(0.0, reality.camera.shake_px) * scale
    angle = rng.uniform(0.0, 2 * math.pi)
    s = model.settings(frame_seed=int(rng.integers(0, 2**63 - 1)),
                       shake_px=(length * math.cos(angle), length * math.sin(angle)))
    s.cx_offset_px *= scale
    s.cy_offset_px *= scale
    light = reality.light
    if light.glare > 0 and rng.random() < 0.7:
        lo, hi = c.min(axis=0), c.max(axis=0)
        s.glare = light.glare
        s.glare_x_px, s.glare_y_px = (float(v) for v in rng.uniform(lo, hi))
        s.glare_sigma_px = light.glare_radius_mm / BOARD_SIDE_MM * board_px
    cam = _v.CameraOptics(model.k, width, height)  # its K follows the board's size: one per image
    out = cam.apply(image, s, "bgr")
    return out, cam.project(c, s).astype(np.float32)


def flat_through_optics(image_bgr: np.ndarray, corners: np.ndarray, reality: Reality, rng: np.random.Generator,
                        size=(640, 400)) -> tuple[np.ndarray, np.ndarray]:
    """A flat image of a board put into a width x height camera frame by a random camera-like
    homography on a table-like background, then through the reality's camera and light
    (optics_on_flat). Returns (BGR image, true board corners in it)."""
    width, height = int(size[0]), int(size[1])
    hom = random_camera_homography(rng, corners, (width, height), board_fraction=(0.3, 0.75))
    bg = [float(v) * rng.uniform(0.6, 1.4) for v in TABLE_BGR]
    warped = _v.warp_perspective(np.ascontiguousarray(image_bgr), hom, width, height, bg)
    return optics_on_flat(warped, apply_homography(hom, corners), reality, rng)


class RealityScreenSource:
    """The phone screen drawn by baxter2048.display (a style drawn per view) through a random
    camera-like homography and a reality's camera and light (flat_through_optics)."""

    def __init__(self, size=(640, 400), levels=LEVELS):
        self.size = size
        self.levels = tuple(levels)

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        screen_rgb, corners = render_screen(board, rng)
        image, corners = flat_through_optics(np.ascontiguousarray(screen_rgb[..., ::-1]), corners,
                                             draw_reality(rng, self.levels), rng, self.size)
        return View(image, board, corners)


def web2048_optics_views(level: str = "nominal", seed: int = 0, margin: float = 0.1):
    """The original web game's screenshots (test only), each at its own size through its own draw of
    `level`'s camera and light (optics_on_flat; reality seed: seed * 1000 + the screenshot's index).
    Each is first padded by `margin` of its size with its own edge pixels (the page goes on around a
    crop), so that the drawn principal point and distortion do not push the board out of the frame."""
    for i, view in enumerate(web2048_views()):
        rng = np.random.default_rng([seed, i, 17])
        h, w = view.image_bgr.shape[:2]
        py, px = int(round(margin * h)), int(round(margin * w))
        padded = np.pad(view.image_bgr, ((py, py), (px, px), (0, 0)), mode="edge")
        image, corners = optics_on_flat(padded, view.corners + np.float32([px, py]),
                                        Reality.sample(level, seed * 1000 + i), rng)
        yield View(image, view.board, corners)
