"""Where the world puts things: the phone on the table (its drawn offset, a nudge), the hand camera on
its mount, the ambient light and the screen's brightness -- functions of poses and drawn values (numpy
in, numpy out), used by sim.World and its faults."""

from __future__ import annotations

import math

import numpy as np


def phone_pose(nominal, centre, bottom_edge, x_mm: float = 0.0, y_mm: float = 0.0, yaw_deg: float = 0.0,
               tilt_deg: float = 0.0) -> np.ndarray:
    """The phone's pose (4x4, world) moved from `nominal` (its pose lying on the table; its x = screen
    right, z out of the screen): tilted up by tilt_deg about its bottom edge (`bottom_edge`: a point, in
    the phone's frame, of the edge where its underside meets the table at the screen's bottom, so that
    it rests on the table, on a stand), turned by yaw_deg about the vertical through `centre` (the
    nominal screen centre, world), and shifted by (x_mm, y_mm) along the world's x and y."""
    pose = np.array(nominal, dtype=np.float64)
    if tilt_deg:
        t, p = math.radians(tilt_deg), np.asarray(bottom_edge, np.float64)
        tilt = np.eye(4)
        tilt[1:3, 1:3] = [[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]]
        tilt[:3, 3] = p - tilt[:3, :3] @ p
        pose = pose @ tilt
    if yaw_deg:
        a, c = math.radians(yaw_deg), np.asarray(centre, np.float64)
        rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
        pose[:3, :3] = rz @ pose[:3, :3]
        pose[:3, 3] = c + rz @ (pose[:3, 3] - c)
    pose[0, 3] += x_mm / 1000.0
    pose[1, 3] += y_mm / 1000.0
    return pose


def mount_offset(x_mm=0.0, y_mm=0.0, z_mm=0.0, roll_deg=0.0, pitch_deg=0.0, yaw_deg=0.0) -> np.ndarray:
    """4x4 offset of the camera from its believed mount, in the camera's (MuJoCo) frame: x image right,
    y image up, z out of the back of the lens; roll about z (the optical axis), pitch about x, yaw about
    y. True mount = believed mount @ offset."""
    r, p, y = (math.radians(v) for v in (roll_deg, pitch_deg, yaw_deg))
    rz = np.array([[math.cos(r), -math.sin(r), 0], [math.sin(r), math.cos(r), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(p), -math.sin(p)], [0, math.sin(p), math.cos(p)]])
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    t = np.eye(4)
    t[:3, :3] = rz @ rx @ ry
    t[:3, 3] = np.array([x_mm, y_mm, z_mm]) / 1000.0
    return t


def brightness_lut(brightness: float) -> np.ndarray | None:
    """uint8 -> uint8 table scaling a display's emitted light by `brightness` in linear light (sRGB
    values in and out); None at 1 (the picture is left as it is)."""
    if brightness == 1.0:
        return None
    v = np.arange(256) / 255.0
    lin = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4) * brightness
    out = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.power(np.maximum(lin, 0), 1 / 2.4) - 0.055)
    return np.clip(np.round(out * 255.0), 0, 255).astype(np.uint8)


def place(core, r, camera: str) -> None:
    """Puts the C++ World `core`'s phone at r's drawn pose, its `camera` at its true mount and its
    ambient light at r's; nothing is touched where the drawn values are the ideal ones, so an ideal
    reality leaves the model bit for bit as it was."""
    ph, cam = r.phone, r.camera
    if any((ph.x_mm, ph.y_mm, ph.yaw_deg, ph.tilt_deg)):
        nominal = core.body_pose("phone")
        local = np.linalg.solve(nominal, core.geom_pose("phone_body"))  # the phone's body box in its frame
        half = core.geom_size("phone_body")
        edge = (local @ np.array([0.0, -half[1], -half[2], 1.0]))[:3]
        core.set_body_pose("phone", phone_pose(nominal, core.screen_frame.center, edge, ph.x_mm, ph.y_mm,
                                               ph.yaw_deg, ph.tilt_deg))
    offsets = (cam.mount_x_mm, cam.mount_y_mm, cam.mount_z_mm, cam.mount_roll_deg, cam.mount_pitch_deg,
               cam.mount_yaw_deg)
    if any(offsets):
        core.set_camera_mount(camera, core.camera_mount(camera) @ mount_offset(*offsets))
    if r.light.ambient != 1.0:
        core.ambient_light = np.asarray(core.ambient_light) * r.light.ambient
