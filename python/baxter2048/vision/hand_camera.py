"""The MuJoCo world's hand camera looking at the phone from random arm poses around the viewing pose,
with camera noise, blur and lighting changes; and views with the real stylus over the board."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from baxter2048 import _core, sim
from baxter2048.vision.screen_camera import camera_effects, render_screen
from baxter2048.vision.views import View

_v = _core.vision

HAND_CAMERA = sim.HAND_CAMERA
# The camera frame that looks straight down at the screen, image "up" = the screen's top (+x of
# Baxter's base): MuJoCo cameras look along -z with +y up, so the columns are x = -y_base,
# y = +x_base, z = +z_base.
LOOK_DOWN = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def _camera_ik_settings():
    """The camera's whole pose is the target (6 of 7 joints' worth): no pull toward the seed, whose bias
    (about 4 um and 5e-5 rad at the default weight) would keep it from the tight tolerances; the spare
    joint stays where the damped Gauss-Newton steps leave it. A few iterations converge."""
    s = _core.control.ArmIkSettings()
    s.posture_weight = 0.0
    s.position_tolerance = 1e-8  # m
    s.axis_tolerance = 1e-7
    s.max_iterations = 15
    return s


def _rotation(axis_angle: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(axis_angle))
    if a < 1e-12:
        return np.eye(3)
    k = axis_angle / a
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * kx @ kx


def project(world, points_world: np.ndarray, width: int, height: int) -> np.ndarray:
    """Nx3 world points -> Nx2 pixels of the hand camera's pinhole render (a C++ sim.World's camera at
    its current pose)."""
    t = world.camera_pose(HAND_CAMERA)
    k = world.camera_intrinsics(HAND_CAMERA, width, height)
    pc = (np.asarray(points_world) - t[:3, 3]) @ t[:3, :3]  # camera frame: x right, y up, looking along -z
    x = k[0, 0] * pc[:, 0] / -pc[:, 2] + k[0, 2]
    y = k[1, 2] - k[1, 1] * pc[:, 1] / -pc[:, 2]
    return np.c_[x, y].astype(np.float32) - 0.5  # pixel centres at integer coordinates


class HandCameraSource:
    """The MuJoCo world's hand camera looking at the phone from random arm poses around the viewing
    pose (camera straight above the screen centre), with camera noise, blur and lighting changes.

    A random pose: the camera target is moved from the viewing pose (distance: see `poses`,
    sideways up to 8 mm, tilted up to 8 degrees, rolled up to 6 degrees) and the arm's joints are solved for it
    by the project's arm IK (control::ArmIk, the camera's whole pose) on the world's own model, so the
    pose is exactly what MuJoCo renders."""

    def __init__(self, scene: str | Path | None = None):
        self.world = _core.sim.World(str(sim.scene_path(scene)))  # the bare world: no game attached
        self.screen = self.world.screen_frame  # the phone does not move: its frame is fixed
        w, h = self.world.screen_size
        self.screen_centre = self.screen.pixel_to_world(np.array([w / 2, h / 2], np.float64))
        self.q_view = np.asarray(sim.VIEWING_Q, np.float64)
        self.ik = _core.control.ArmIk(self.world, HAND_CAMERA, True, _camera_ik_settings())

    def solve_pose(self, q0, p_star, r_star) -> np.ndarray:
        """Joint angles that put the hand camera at position p_star with orientation r_star (3x3, MuJoCo's
        camera frame: it looks along its -z, image up = +y), starting from q0."""
        return np.asarray(self.ik.solve_pose(p_star, r_star, np.asarray(q0, np.float64)).q)

    # Where the camera goes: half the images near the robot's own viewing pose (sim.VIEWING_Q: 17 cm
    # above the screen centre at 640 x 400, where the board is ~135 px wide), the rest closer or at
    # the camera's native 1280 x 800, so that the reader also works for other viewing poses.
    # (size, distance range in metres, probability)
    poses = (((640, 400), (0.15, 0.19), 0.5), ((640, 400), (0.08, 0.15), 0.25), ((1280, 800), (0.09, 0.22), 0.25))

    def random_target(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
        """(camera position, camera orientation 3x3, render size) of a random camera pose around the
        viewing pose, over the phone at its nominal spot."""
        k = rng.choice(len(self.poses), p=[p[2] for p in self.poses])
        size, distances, _ = self.poses[k]
        d = rng.uniform(*distances)
        p = self.screen_centre + np.r_[rng.uniform(-0.008, 0.008, 2), d]
        tilt = rng.normal(0, 1, 3)
        tilt[2] = 0
        tilt *= math.radians(rng.uniform(0, 8)) / max(np.linalg.norm(tilt), 1e-9)
        r = _rotation(tilt) @ LOOK_DOWN @ _rotation(np.r_[0, 0, math.radians(rng.uniform(-6, 6))])
        return p, r, size

    def random_pose(self, rng: np.random.Generator) -> tuple[np.ndarray, tuple[int, int]]:
        """(joint angles, render size) of a random camera pose around the viewing pose."""
        p, r, size = self.random_target(rng)
        return self.solve_pose(self.q_view, p, r), size

    def project(self, points_world: np.ndarray, width: int, height: int) -> np.ndarray:
        """Nx3 world points -> Nx2 image pixels of the hand camera at the world's current pose."""
        return project(self.world, points_world, width, height)

    def view(self, board: np.ndarray, rng: np.random.Generator) -> View:
        screen_rgb, corners_px = render_screen(board, rng)
        self.world.set_screen_texture(np.ascontiguousarray(screen_rgb))
        q, (width, height) = self.random_pose(rng)
        self.world.set_qpos(q)
        rgb = self.world.render(HAND_CAMERA, width, height)
        corners = self.project(self.screen.pixel_to_world(np.asarray(corners_px, np.float64)), width, height)
        bgr = np.ascontiguousarray(rgb[..., ::-1])
        return View(camera_effects(bgr, rng), board, corners)


def stylus_view(cam: HandCameraSource, board: np.ndarray, rng: np.random.Generator):
    """A hand-camera view where the real stylus (fixed in the camera's view, at the top of the
    image) lies over the board's top row; returns (view, per-cell stylus coverage [16])."""
    screen_rgb, corners_px = render_screen(board, rng)
    corners_world = cam.screen.pixel_to_world(np.asarray(corners_px, np.float64))
    width, height = 640, 400
    d = rng.uniform(0.09, 0.13)
    target = np.array([rng.uniform(330, 430), rng.uniform(4, 30)])  # a top-row cell's top under the stylus
    col = rng.integers(4)
    p = cam.screen_centre + np.r_[0, 0, d]
    q = cam.q_view
    for _ in range(3):  # move the camera until the chosen cell's top edge is at `target`
        q = cam.solve_pose(q, p, LOOK_DOWN)
        cam.world.set_qpos(q)
        c = cam.project(corners_world, width, height)
        top_left, top_right = c[0], c[1]
        u = top_left + (top_right - top_left) * (0.125 + 0.25 * col)
        err = target - u
        f = cam.world.camera_intrinsics(HAND_CAMERA, width, height)[0, 0]
        # Image x = -y_base and image y (down) = -x_base: the camera moving by +dx_base moves the
        # scene down in the image by f * dx / d, by +dy_base moves it right.
        p = p + np.r_[err[1], err[0], 0] * d / f
    q = cam.solve_pose(q, p, LOOK_DOWN)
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
