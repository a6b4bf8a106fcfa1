"""The board's pose in the base frame and the hand camera's calibration errors, fitted together from
several views of the board (and, when the arm has felt it, the glass' height at a few points).

A single view confounds the board's pose with the camera's errors: a focal length 2 % off puts the
board 3 mm too far, a principal point 6 px off or a mount tilted half a degree shifts it 2 mm
sideways, a mount rolled half a degree turns it by as much. Views from known arm poses (the joint
encoders and the nominal kinematics) separate them: a view from higher up changes the board's image
size by a known ratio (the focal length), a view rolled about the optical axis turns the camera's
own offsets in the base frame while the board stays put (the mount's translation and tilt, the
principal point), a view from beside the board moves it across the image along the camera's true
axes (the mount's roll), a tilted view adds perspective. Touch points fix the glass' plane.

The model is OpenCV's (pinhole, one focal scale for both axes, principal point, radial k1, k2): the
robot's believed calibration plus corrections with weak priors, the board a square of known side.
Poses are 4x4 in the base frame; camera frames are OpenCV's (x right, y down, z forward), as
`kinematics.Arm(tip="right_hand_camera")` gives them. Board frame: origin at the board's centre on
the glass, x along its top edge to the right, y up the screen, z out of the glass (as
`_core.vision.ScreenLocalizer`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Parameter blocks of the fit: board pose (rotation vector, translation in m, both in the board's
# frame about the initial estimate), camera correction (the same, in the camera frame: the true
# camera is the believed one times this), focal scale - 1, principal point offset (px), k1, k2.
N_PARAMS = 17
_BOARD = slice(0, 6)
_CAMERA = slice(6, 12)


@dataclass
class Priors:
    """Standard deviations of the camera corrections' priors (they only settle what the views leave
    open) and of the measurements."""

    mount_rad: float = 0.02        # ~1.1 deg
    mount_m: float = 0.005
    focal_scale: float = 0.05
    principal_px: float = 15.0
    k1: float = 0.1
    k2: float = 0.03
    corner_px: float = 0.3         # a corner's image position
    touch_m: float = 0.00005       # a felt point's distance to the glass


@dataclass
class View:
    """One picture: the believed camera pose (FK of the measured joints) and the board's four image
    corners, ordered as the board's TL, TR, BR, BL (see `order_corners`)."""

    camera_pose: np.ndarray
    corners: np.ndarray


@dataclass
class Fit:
    board_pose: np.ndarray            # 4x4 board in the base frame
    camera_correction: np.ndarray     # 4x4 true camera in the believed camera frame
    focal_scale: float
    principal_offset_px: np.ndarray   # (dx, dy)
    distortion: tuple[float, float]   # k1, k2
    rms_px: float                     # corner residuals
    touch_rms_m: float
    iterations: int
    params: np.ndarray = field(repr=False, default=None)
    view_rms_px: np.ndarray = field(repr=False, default=None)  # corner residuals of each view


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation(rvec: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation matrix of a rotation vector."""
    a = float(np.linalg.norm(rvec))
    if a < 1e-12:
        return np.eye(3) + skew(rvec)
    k = skew(np.asarray(rvec) / a)
    return np.eye(3) + np.sin(a) * k + (1.0 - np.cos(a)) * k @ k


def transform(rvec: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation(rvec)
    out[:3, 3] = t
    return out


def board_corners(side: float) -> np.ndarray:
    """4 x 3: the board's TL, TR, BR, BL in its own frame."""
    h = 0.5 * side
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


def project(points_cam: np.ndarray, k: np.ndarray, k1: float = 0.0, k2: float = 0.0) -> np.ndarray:
    """N x 3 points in an OpenCV camera frame -> N x 2 pixels (OpenCV's radial model)."""
    z = points_cam[:, 2]
    x, y = points_cam[:, 0] / z, points_cam[:, 1] / z
    r2 = x * x + y * y
    f = 1.0 + k1 * r2 + k2 * r2 * r2
    return np.stack([k[0, 0] * x * f + k[0, 2], k[1, 1] * y * f + k[1, 2]], axis=1)


def predict(board_pose: np.ndarray, camera_pose: np.ndarray, k: np.ndarray, side: float,
            k1: float = 0.0, k2: float = 0.0) -> np.ndarray:
    """4 x 2: where a camera at camera_pose sees the board's TL, TR, BR, BL."""
    p = board_pose[:3, :3] @ board_corners(side).T + board_pose[:3, 3:4]
    cam = np.linalg.inv(camera_pose)
    return project((cam[:3, :3] @ p + cam[:3, 3:4]).T, k, k1, k2)


def order_corners(corners: np.ndarray, predicted: np.ndarray) -> np.ndarray:
    """The extractor's corners (image TL, TR, BR, BL) renumbered as the board's: of the four cyclic
    orders (the camera may be rolled), the one closest to the prediction."""
    corners = np.asarray(corners, dtype=np.float64)
    best = min(range(4), key=lambda s: float(np.sum((np.roll(corners, -s, axis=0) - predicted) ** 2)))
    return np.roll(corners, -best, axis=0)


class _Problem:
    def __init__(self, views, k, side, board0, touches, priors: Priors):
        self.views = views
        self.k = np.asarray(k, dtype=np.float64)
        self.side = side
        self.board0 = np.asarray(board0, dtype=np.float64)
        self.touches = np.zeros((0, 3)) if touches is None else np.asarray(touches, dtype=np.float64).reshape(-1, 3)
        self.priors = priors
        self.corners_local = board_corners(side)
        self.measured = np.concatenate([np.asarray(v.corners, dtype=np.float64).reshape(-1) for v in views])
        self.inv_cams = np.stack([np.linalg.inv(v.camera_pose) for v in views])  # V x 4 x 4
        p = priors
        self.prior_sigma = np.r_[[p.mount_rad] * 3, [p.mount_m] * 3, p.focal_scale, [p.principal_px] * 2, p.k1, p.k2]

    def unpack(self, x: np.ndarray):
        board = self.board0 @ transform(x[0:3], x[3:6])
        correction = transform(x[6:9], x[9:12])
        k = self.k.copy()
        k[0, 0] *= 1.0 + x[12]
        k[1, 1] *= 1.0 + x[12]
        k[0, 2] += x[13]
        k[1, 2] += x[14]
        return board, correction, k, x[15], x[16]

    def residuals(self, x: np.ndarray) -> np.ndarray:
        board, correction, k, k1, k2 = self.unpack(x)
        p_base = board[:3, :3] @ self.corners_local.T + board[:3, 3:4]  # 3 x 4
        t = np.linalg.inv(correction) @ self.inv_cams  # every view's base -> true camera, V x 4 x 4
        cam = t[:, :3, :3] @ p_base + t[:, :3, 3:4]     # V x 3 x 4
        pixels = project(cam.transpose(0, 2, 1).reshape(-1, 3), k, k1, k2).reshape(-1)
        r = [(pixels - self.measured) / self.priors.corner_px]
        if len(self.touches):
            n, o = board[:3, 2], board[:3, 3]
            r.append(((self.touches - o) @ n) / self.priors.touch_m)
        r.append(x[6:] / self.prior_sigma)
        return np.concatenate(r)


def fit(views: list[View], k, side: float, board0: np.ndarray, touches=None, priors: Priors | None = None,
        max_iterations: int = 30, fit_camera: bool = True) -> Fit:
    """Levenberg-Marquardt over the board's pose and (with fit_camera) the camera's corrections.

    k: the believed 3x3 intrinsics (OpenCV convention); board0: the initial board pose (a single
    view's PnP); touches: N x 3 points of the glass' surface the stylus felt (base frame)."""
    if not views:
        raise ValueError("camera fit: no views")
    problem = _Problem(views, k, side, board0, touches, priors or Priors())
    free = np.ones(N_PARAMS, dtype=bool)
    if not fit_camera:
        free[6:] = False
    x = np.zeros(N_PARAMS)
    r = problem.residuals(x)
    cost = float(r @ r)
    lam = 1e-3
    eps = np.r_[[1e-6] * 3, [1e-7] * 3, [1e-6] * 3, [1e-7] * 3, 1e-6, 1e-3, 1e-3, 1e-5, 1e-5]
    iterations = 0
    while iterations < max_iterations:
        iterations += 1
        jac = np.zeros((len(r), N_PARAMS))
        for i in np.flatnonzero(free):
            dx = np.zeros(N_PARAMS)
            dx[i] = eps[i]
            jac[:, i] = (problem.residuals(x + dx) - r) / eps[i]
        jf = jac[:, free]
        h = jf.T @ jf
        g = jf.T @ r
        improved = done = False
        for _ in range(8):
            step = np.linalg.solve(h + lam * np.diag(np.diag(h) + 1e-12), -g)
            x_new = x.copy()
            x_new[free] += step
            r_new = problem.residuals(x_new)
            cost_new = float(r_new @ r_new)
            if cost_new < cost:
                improved = True
                x, r, lam = x_new, r_new, max(lam / 10, 1e-9)
                done = cost - cost_new < 1e-10 * max(cost, 1.0) or np.max(np.abs(step)) < 1e-10
                cost = cost_new
                break
            lam *= 10
        if not improved or done:
            break
    board, correction, k_fit, k1, k2 = problem.unpack(x)
    n_px = len(problem.measured)
    corner_r = r[:n_px] * problem.priors.corner_px
    nt = len(problem.touches)
    touch_r = r[n_px:n_px + nt] * problem.priors.touch_m
    return Fit(board_pose=board, camera_correction=correction, focal_scale=1.0 + x[12],
               principal_offset_px=x[13:15].copy(), distortion=(float(k1), float(k2)),
               rms_px=float(np.sqrt(np.mean(corner_r ** 2))),
               touch_rms_m=float(np.sqrt(np.mean(touch_r ** 2))) if nt else 0.0, iterations=iterations, params=x,
               view_rms_px=np.sqrt(np.mean(corner_r.reshape(len(views), -1) ** 2, axis=1)))
