"""The hand camera as the world has it: the simulator's pinhole render seen through the drawn camera
and light of a `Reality` (the C++ `baxter2048._core.vision.CameraOptics` does the pixels).

    from baxter2048 import camera_optics, reality, sim
    cam = camera_optics.CameraModel(reality.Reality.sample("nominal", seed=3), world.camera_intrinsics())
    image = cam.see(world.hand_image(), camera_pose=world.camera_pose(), screen=world.screen_frame)

This is the world side (it reads the drawn reality and the true poses); the robot gets only the image.
Each `see` draws its frame's noise seed and arm shake from the reality's "camera_frames" stream, so a
reality seed reproduces the same frames in the same order. At `ideal` the image comes back unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from baxter2048 import _core
from baxter2048.reality import AE_TARGET, Reality

_v = _core.vision

# OpenCV's camera frame (x right, y down, z forward) in a MuJoCo camera's frame (looks along -z, up +y).
MUJOCO_TO_OPENCV = np.diag([1.0, -1.0, -1.0, 1.0])


def opencv_intrinsics(k_render) -> np.ndarray:
    """The simulator's intrinsics (pixel centres at i + 0.5, principal point at w/2, h/2) in OpenCV's
    convention (pixel centres at integers): the principal point moves by half a pixel."""
    k = np.array(k_render, dtype=np.float64)
    if k.shape != (3, 3):
        raise ValueError(f"intrinsics must be 3x3, got shape {k.shape}")
    k[0, 2] -= 0.5
    k[1, 2] -= 0.5
    return k


def specular_point(lamp, camera, screen) -> np.ndarray | None:
    """Where the lamp (a point, world frame) mirrors in the glass towards the camera (a point): the
    point of the glass's plane on the line from the camera to the lamp's mirror image. `screen`: the
    glass (sim.ScreenFrame, or anything with its center, right, up, normal, half_width, half_height).
    None when the point falls outside the glass or the lamp or camera is behind it."""
    lamp, camera = np.asarray(lamp, float), np.asarray(camera, float)
    n, p0 = np.asarray(screen.normal, float), np.asarray(screen.center, float)
    if (lamp - p0) @ n <= 0 or (camera - p0) @ n <= 0:
        return None
    mirrored = lamp - 2.0 * ((lamp - p0) @ n) * n
    d = mirrored - camera
    p = camera + ((p0 - camera) @ n) / (d @ n) * d
    if abs((p - p0) @ np.asarray(screen.right, float)) > screen.half_width or \
            abs((p - p0) @ np.asarray(screen.up, float)) > screen.half_height:
        return None
    return p


class CameraModel:
    """One game's hand camera: `see(render)` gives what the true camera records."""

    def __init__(self, reality: Reality, k_render, size=(640, 400)):
        self.reality = reality
        self.size = (int(size[0]), int(size[1]))
        self.k = opencv_intrinsics(k_render)
        self._optics = _v.CameraOptics(self.k, self.size[0], self.size[1])
        self._frames = reality.stream("camera_frames")
        self.last_settings = None

    @property
    def true_intrinsics(self) -> np.ndarray:
        """The true camera's K (OpenCV convention): what a perfect calibration would find."""
        return self._optics.true_intrinsics(self.settings())

    def lamp_position(self, screen_centre) -> np.ndarray:
        """The main lamp in the world frame: distance, azimuth (about the world's z from its x) and
        elevation from the screen's centre."""
        li = self.reality.light
        a, e = math.radians(li.azimuth_deg), math.radians(li.elevation_deg)
        return np.asarray(screen_centre, float) + li.distance_m * np.array(
            [math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])

    def settings(self, camera_pose=None, screen=None, image_velocity_px_s=(0.0, 0.0), frame_seed: int = 0,
                 shake_px=(0.0, 0.0), exposure_ev: float = 0.0):
        """The optics settings of one frame. The glare needs the camera's true pose (4x4, MuJoCo's
        camera frame) and the glass (sim.ScreenFrame); without them there is none. exposure_ev: the
        camera's exposure compensation (a setting the robot may change), added to the auto-exposure's
        own error."""
        c, li = self.reality.camera, self.reality.light
        s = _v.OpticsSettings()
        s.focal_scale = c.focal_scale
        s.cx_offset_px, s.cy_offset_px = c.cx_px, c.cy_px
        s.k1, s.k2 = c.k1, c.k2
        s.intensity, s.colour_temp_k = li.intensity, li.colour_temp_k
        s.auto_exposure = bool(c.auto_exposure)
        s.ae_target, s.ae_bias_ev = AE_TARGET, c.ae_bias_ev + float(exposure_ev)
        s.shot_noise, s.read_noise = c.shot_noise, c.read_noise
        s.seed = int(frame_seed)
        exposure = c.exposure_ms / 1000.0
        s.blur_dx_px = image_velocity_px_s[0] * exposure + shake_px[0]
        s.blur_dy_px = image_velocity_px_s[1] * exposure + shake_px[1]
        if li.glare > 0 and camera_pose is not None and screen is not None:
            cam = np.asarray(camera_pose, float)
            p = specular_point(self.lamp_position(screen.center), cam[:3, 3], screen)
            if p is not None:
                x = np.linalg.inv(cam @ MUJOCO_TO_OPENCV) @ np.append(p, 1.0)
                if x[2] > 0:
                    s.glare = li.glare
                    s.glare_x_px = float(self.k[0, 0] * x[0] / x[2] + self.k[0, 2])
                    s.glare_y_px = float(self.k[1, 1] * x[1] / x[2] + self.k[1, 2])
                    s.glare_sigma_px = float(self.k[0, 0] * li.glare_radius_mm / 1000.0 / x[2])
        return s

    def see(self, render_rgb, camera_pose=None, screen=None, image_velocity_px_s=(0.0, 0.0),
            exposure_ev: float = 0.0) -> np.ndarray:
        """The camera's H x W x 3 uint8 RGB image of the world's pinhole render (RGB, as sim renders);
        camera_pose and screen place the glare, image_velocity_px_s (the scene's motion across the
        image during the exposure) blurs it, exposure_ev compensates the auto-exposure."""
        image = np.ascontiguousarray(render_rgb, dtype=np.uint8)
        if image.shape != (self.size[1], self.size[0], 3):
            raise ValueError(f"the render must be {self.size[1]} x {self.size[0]} x 3, got {image.shape}")
        seed = int(self._frames.integers(0, 2**63 - 1))
        length = self._frames.uniform(0.0, self.reality.camera.shake_px)
        angle = self._frames.uniform(0.0, 2 * math.pi)
        s = self.settings(camera_pose, screen, image_velocity_px_s, seed,
                          (length * math.cos(angle), length * math.sin(angle)), exposure_ev)
        self.last_settings = s
        return self._optics.apply(image, s, "rgb")
