"""The board extractor under a specular glare patch: hand-camera views of `hard` worlds whose drawn glare
lies on or near the board (the viewing pose and views like the localization's calibration views:
closer, rolled, shifted left or right, tilted), each with its true board corners (the board's corners
on the glass through the true camera: pinhole render, then the drawn optics). The board must be found
with its corners within a pixel or so; a glare patch on a page with no board is no board.

`glare_cases(...)` is the reproducible generator of such views (also used to measure the extractor:
`python tests/python/test_vision_glare.py --worlds 300` prints the found fraction and corner errors)."""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np
import pytest
from baxter2048 import _core, display, sim
from baxter2048.camera_optics import CameraModel
from baxter2048.reality import Reality
from baxter2048.vision.hand_camera import HAND_CAMERA, HandCameraSource, project
from baxter2048.vision.reality_camera import camera_over_phone
from baxter2048.vision.viewing_pose import play_board

_v = _core.vision
SIZE = (640, 400)
# Camera moves from the viewing pose, in the spirit of the localization's calibration views: (name,
# shift in the camera's own frame (m; x right, y up, z backward), rotation about the board's centre
# (rotation vector in the glass' frame: right, up, normal; rad), roll about the optical axis (rad)).
VIEWS = (
    ("viewing", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),
    ("closer", (0.0, 0.0, -0.05), (0.0, 0.0, 0.0), 0.0),
    ("rolled", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), math.pi),
    ("left", (-0.06, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),
    ("right", (0.06, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),
    ("tilted up", (0.0, 0.0, 0.0), (0.25, 0.0, 0.0), 0.0),
    ("tilted right", (0.0, 0.0, 0.0), (0.0, 0.25, 0.0), 0.0),
    ("tilted down", (0.0, 0.0, 0.0), (-0.25, 0.0, 0.0), 0.0),
    ("tilted left", (0.0, 0.0, 0.0), (0.0, -0.25, 0.0), 0.0),
)


@dataclass
class GlareCase:
    seed: int              # Reality.sample("hard", seed)
    view: str
    image_rgb: np.ndarray  # H x W x 3 uint8
    corners: np.ndarray    # 4x2 true board corners (TL, TR, BR, BL of the image)
    glare_px: tuple        # (x, y, sigma) of the drawn glare patch
    board: np.ndarray


def _rodrigues(rv: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(rv))
    if angle < 1e-12:
        return np.eye(3)
    k = rv / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def _image_order(corners: np.ndarray) -> np.ndarray:
    """Board corners in the extractor's order (TL, TR, BR, BL on screen: by angle about the centroid,
    starting from the smallest x + y), whatever the camera's roll."""
    c = corners - corners.mean(axis=0)
    order = np.argsort(np.arctan2(c[:, 1], c[:, 0]))
    ordered = corners[order]
    start = int(np.argmin(ordered.sum(axis=1)))
    return np.roll(ordered, -start, axis=0)


def _distance_to_quad(p: np.ndarray, quad: np.ndarray) -> float:
    """0 inside the (convex) quadrilateral, else the distance to its outline."""
    inside = True
    best = np.inf
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        d = b - a
        t = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(a + t * d - p)))
        inside &= (d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0])) >= 0
    return 0.0 if inside or _all_left(p, quad[::-1]) else best


def _all_left(p, quad) -> bool:
    return all((quad[(i + 1) % 4][0] - quad[i][0]) * (p[1] - quad[i][1]) -
               (quad[(i + 1) % 4][1] - quad[i][1]) * (p[0] - quad[i][0]) >= 0 for i in range(4))


class GlareViews:
    """Views of hard worlds from the viewing pose over the phone's true pose, moved as VIEWS says."""

    def __init__(self):
        self.camera = HandCameraSource()  # the robot's own model: its IK
        self.camera.world.set_qpos(sim.VIEWING_Q)
        t = self.camera.world.camera_pose(HAND_CAMERA)
        self.position, self.rotation = t[:3, 3].copy(), t[:3, :3].copy()
        screen = self.camera.screen
        x0, y0, x1, y1 = display.LAYOUT.board_px
        self.board_centre = np.asarray(screen.pixel_to_world(np.array([(x0 + x1) / 2, (y0 + y1) / 2])))
        self.glass_axes = np.c_[screen.right, screen.up, screen.normal]

    def target(self, view, jitter: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The camera's pose over the phone at its nominal spot for one of VIEWS, its position moved by
        `jitter` (m, the camera's own frame)."""
        _, shift, rotate, roll = view
        r = self.rotation @ _rodrigues(np.array([0.0, 0.0, roll]))
        p = self.position + self.rotation @ (np.asarray(shift) + jitter)
        turn = _rodrigues(self.glass_axes @ np.asarray(rotate))
        return self.board_centre + turn @ (p - self.board_centre), turn @ r

    def see(self, reality: Reality, board: np.ndarray, score: int, position, rotation):
        """(RGB image, true corners in image order, glare (x, y, sigma) or None) of the world of
        `reality` seen from the camera pose (position, rotation) given over the phone's nominal spot."""
        world = sim.World(reality=reality)
        q, _ = camera_over_phone(self.camera, world, position, rotation)
        world.set_qpos(q)
        world.set_screen(display.draw(board, score=score))
        core = world.core
        width, height = SIZE
        render = core.render(HAND_CAMERA, width, height)
        model = CameraModel(reality, core.camera_intrinsics(HAND_CAMERA, width, height), SIZE)
        rgb = model.see(render, camera_pose=core.camera_pose(HAND_CAMERA), screen=core.screen_frame)
        x0, y0, x1, y1 = display.LAYOUT.board_px
        on_glass = core.screen_frame.pixel_to_world(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64))
        pinhole = project(core, on_glass, width, height)
        s = model.last_settings
        corners = np.asarray(_v.CameraOptics(model.k, width, height).project(pinhole.astype(np.float64), s))
        glare = (s.glare_x_px, s.glare_y_px, s.glare_sigma_px) if s.glare > 0 else None
        return rgb, _image_order(corners), glare


def glare_cases(worlds: int = 300, first_seed: int = 5_000_000, near_sigmas: float = 1.0, views=VIEWS):
    """The views (of VIEWS) of hard worlds Reality.sample("hard", first_seed + i), i < worlds, whose glare
    patch's centre lies within near_sigmas * its sigma of the board (inside counts), with the whole board
    in the frame. Each world's board and score and the views' jitter (up to 1 cm) come from a generator
    seeded by the world's seed: the same cases every time."""
    gv = GlareViews()
    for i in range(worlds):
        seed = first_seed + i
        reality = Reality.sample("hard", seed)
        if reality.light.glare <= 0:
            continue
        rng = np.random.default_rng([seed, 71])
        board = play_board(rng)
        score = int(rng.integers(0, 100_000))
        for view in views:
            jitter = np.r_[rng.uniform(-0.01, 0.01, 2), 0.0]
            image, corners, glare = gv.see(reality, board, score, *gv.target(view, jitter))
            if glare is None:
                continue
            inside = np.all((corners > 3) & (corners < np.array(SIZE) - 4))
            if inside and _distance_to_quad(np.array(glare[:2]), corners) <= near_sigmas * glare[2]:
                yield GlareCase(seed, view[0], image, corners, glare, board)


def corner_error(found: np.ndarray, truth: np.ndarray) -> float:
    """Max over the 4 corners of the distance (px)."""
    return float(np.max(np.linalg.norm(np.asarray(found, np.float64) - truth, axis=1)))


def measure(cases, extractor=None) -> dict:
    extractor = extractor if extractor is not None else _v.BoardExtractor(_v.ExtractorOptions())
    errors, reasons, n = [], {}, 0
    for case in cases:
        n += 1
        e = extractor.extract(case.image_rgb, "rgb")
        if e.found:
            errors.append(corner_error(e.corners, case.corners))
        else:
            reasons[e.reason] = reasons.get(e.reason, 0) + 1
    err = np.array(errors)
    return {"cases": n, "found": len(errors) / max(n, 1),
            "within_1px": float(np.sum(err <= 1.0)) / max(n, 1),
            "within_2px": float(np.sum(err <= 2.0)) / max(n, 1),
            "median_px": float(np.median(err)) if len(err) else None,
            "p95_px": float(np.percentile(err, 95)) if len(err) else None,
            "max_px": float(err.max()) if len(err) else None, "reasons": reasons}


# ----------------------------------------------------------------------------------------- tests
@pytest.fixture(scope="module")
def cases():
    try:
        return list(glare_cases(worlds=25))
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo world here: {exc}")


def test_the_generator_finds_glare_on_the_board_in_hard_worlds(cases):
    assert len(cases) >= 20
    assert len({c.view for c in cases}) >= 4


def test_a_board_under_a_glare_patch_is_found_with_its_corners_within_a_pixel(cases):
    # These 25 views (seeds 5000000-5000024): every board found, 88 % within 1 px, all within 2 px
    # (before the extractor looked past glare: 88 % found, 76 % within 1 px).
    figures = measure(cases)
    assert figures["found"] >= 0.96, figures
    assert figures["within_1px"] >= 0.84, figures
    assert figures["within_2px"] >= 0.96, figures


def test_a_glare_patch_on_a_page_without_a_board_is_no_board():
    rng = np.random.default_rng(5)
    extractor = _v.BoardExtractor(_v.ExtractorOptions())
    for k in range(20):
        image = np.full((400, 640, 3), rng.uniform(120, 240, 3), np.float64)
        y, x = np.mgrid[0:400, 0:640]
        cx, cy, sigma = rng.uniform(100, 540), rng.uniform(80, 320), rng.uniform(15, 60)
        image += 400.0 * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * sigma**2))[..., None]
        image += rng.normal(0, 2, image.shape)
        rgb = np.clip(image, 0, 255).astype(np.uint8)
        assert not extractor.extract(rgb, "rgb").found, k


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", type=int, default=300)
    parser.add_argument("--first-seed", type=int, default=5_000_000)
    args = parser.parse_args()
    import json

    print(json.dumps(measure(glare_cases(args.worlds, args.first_seed)), indent=1))
