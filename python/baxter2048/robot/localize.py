"""Where the phone is, from what the robot has: the hand camera, its joint encoders, its nominal
kinematics and camera calibration, and the contact it feels through its joints.

The procedure (`Localizer.locate`):
  1. look from the viewing pose; if the board is not in view, scan: viewing poses higher up over a
     grid around the phone's nominal spot, until one sees it (else RobotFailure saying what was seen);
  2. one view's PnP (`_core.vision.ScreenLocalizer`, the believed intrinsics) and the camera's pose
     from forward kinematics of the measured joints give the board's pose in the base frame; the
     camera moves to the viewing pose over that estimate and looks again (from beside it, or round the
     board's centre, where a glare patch hides the board there);
  3. calibration views around it (closer, rolled half a turn, to either side, tilted; see
     `CALIBRATION_VIEWS`) and one fit of the board's pose together with the camera's calibration
     errors (`camera_fit`): a single view would confound them by millimetres;
  4. the stylus feels the glass at three points outside the board (`touch.feel`) and the fit is
     redone with the glass' plane through them: the height and tilt come from touch.
The estimate places the phone of the robot's own model (`RobotModel.place_phone`), where the swipes
are planned -- shifted against the sag the touches felt (the true arm, whose masses its controllers'
gravity model does not quite know, lands that far from where it is sent) and a little into the glass
(RobotSettings.press_margin_m) -- and sets the viewing pose over it. During the game `moved` compares each reading's
board corners with where the estimate says they must be: a board that moved in the image is
localized again.
"""

from __future__ import annotations

import itertools
import time
from collections import Counter
from dataclasses import dataclass, field

import cv2
import numpy as np

from baxter2048 import _core, camera_optics
from baxter2048.robot import camera_fit, glare, touch
from baxter2048.robot.body import Body
from baxter2048.robot.settings import LocalizeSettings, NoClearPath, RobotFailure

# Calibration views, relative to the viewing pose over the board (the camera straight above the
# board's centre at the nominal viewing distance, image up = the screen's up): (name, shift of the
# camera in its own frame (m), rotation about the board's centre (rotation vector in the board's
# frame, rad), roll about the optical axis (rad)). Alternatives follow a view the arm cannot reach.
CALIBRATION_VIEWS = (
    ("closer", (0.0, 0.0, 0.05), (0.0, 0.0, 0.0), 0.0),
    ("rolled", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), np.pi),
    ("left", (-0.06, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),
    ("right", (0.06, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),
    ("tilted up", (0.0, 0.0, 0.0), (0.25, 0.0, 0.0), 0.0),
    ("tilted right", (0.0, 0.0, 0.0), (0.0, 0.25, 0.0), 0.0),
)
ALTERNATIVE_VIEWS = {
    "rolled": ("rolled left", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), np.pi / 2),
    "tilted up": ("tilted down", (0.0, 0.0, 0.0), (-0.25, 0.0, 0.0), 0.0),
    "tilted right": ("tilted left", (0.0, 0.0, 0.0), (0.0, -0.25, 0.0), 0.0),
}
# The second look, over the first estimate: the camera's shifts (its own frame, m) tried in turn.
LOOK_AGAIN_SHIFTS = ((0.0, 0.0, 0.0), (0.02, 0.0, 0.0), (-0.02, 0.0, 0.0), (0.0, 0.02, 0.0), (0.0, -0.02, 0.0))
# A calibration view whose picture shows no board is taken again with the camera moved this far away
# from the brightest spot where the board should be (a glare patch on its outline).
GLARE_SHIFT_M = 0.03
# A reading's re-captures away from the cells a glare patch hides go round the board's centre (the
# camera aimed at it all along) towards those cells: by GLARE_ORBIT_STEP_RAD at the first, a step more
# at each next, at most GLARE_ORBIT_MAX_RAD. At the viewing distance (0.17 m) a step moves the camera
# 3.4 cm and the patch on the glass about as far (Localizer.orbit_q): a `hard` patch (sigma up to 20
# mm, 1.5 times full scale at its peak) whitens cells some 40 mm from its centre, and needs two. The
# second look of Localizer.locate goes round the same way where a patch hides the whole board.
GLARE_ORBIT_STEP_RAD = 0.2
GLARE_ORBIT_MAX_RAD = 0.6
# Viewing poses where the arm cannot reach the one over the board: (the camera backed off along its
# axis (m), rotated about the board's centre (rotation vector in the board's frame, rad)), in turn.
VIEWING_ALTERNATIVES = ((0.0, (0.0, 0.0, 0.0)), (0.03, (0.0, 0.0, 0.0)), (0.0, (0.15, 0.0, 0.0)),
                        (0.0, (-0.15, 0.0, 0.0)), (0.0, (0.0, 0.15, 0.0)), (0.0, (0.0, -0.15, 0.0)),
                        (0.06, (0.0, 0.0, 0.0)), (0.03, (0.15, 0.0, 0.0)), (0.03, (-0.15, 0.0, 0.0)))
# The fewest views a fit keeps when it leaves out the views that disagree most.
MIN_FIT_VIEWS = 3
# Where, beyond the middle of each side of the board (CSS px out), the picture is sampled to tell the
# page (above and below the board, 200 px) from the phone's edge (beside it, 20 px); a probe is page
# at PAGE_LEVEL of the page's level or brighter.
PAGE_PROBES_CSS = tuple(range(40, 221, 20))
PAGE_LEVEL = 0.85



# Where the stylus feels the glass: screen pixels outside the board (above it, two; below it, one),
# and for each the points tried in its place, in turn, where the arm reaches it only at the edge of
# its reach (touch.reachable: a phone that lies far off, or was pushed away).
TOUCH_POINTS_PX = ((120.0, 200.0), (520.0, 200.0), (320.0, 1170.0))
TOUCH_ALTERNATIVES_PX = (((120.0, 320.0), (240.0, 200.0), (120.0, 1100.0)),
                         ((520.0, 320.0), (400.0, 200.0), (520.0, 1100.0)),
                         ((120.0, 1170.0), (520.0, 1170.0), (320.0, 200.0)))
# Where none of those is reached well, the nearest of these (the page above and below the board, off
# its buttons) that is, and lies at least TOUCH_SPREAD_PX from the points already felt.
TOUCH_FALLBACK_PX = tuple((x, y) for y in (90.0, 200.0, 320.0, 1040.0, 1170.0, 1300.0)
                          for x in (60.0, 160.0, 260.0, 360.0, 460.0, 580.0))
TOUCH_SPREAD_PX = 200.0


@dataclass
class PhoneEstimate:
    """Where the robot believes the phone is."""

    board_pose: np.ndarray                 # 4x4 in the base frame (see camera_fit)
    fit: camera_fit.Fit
    contacts: list                         # touch.Contact
    views: int                             # pictures the fit used
    scan_poses: int                        # scan poses tried before the board was seen (0: seen at once)
    compute_s: float                       # seconds of image processing and fitting
    single_view_pose: np.ndarray = field(repr=False, default=None)  # step 2's estimate
    sag: np.ndarray = field(default_factory=lambda: np.zeros(3))     # the arm's, felt by the touches (m)
    compute_cpu_s: float = 0.0             # the same computing in this thread's CPU seconds (a shared
                                           # machine's wall time counts the other jobs' turns too)


def _rotation_about(point: np.ndarray, rvec_world: np.ndarray) -> np.ndarray:
    """4x4: the rotation by rvec (world axes) about `point`."""
    t = np.eye(4)
    t[:3, :3] = camera_fit.rotation(np.asarray(rvec_world, dtype=np.float64))
    t[:3, 3] = point - t[:3, :3] @ point
    return t


def _turned(rotate, first) -> np.ndarray:
    """The rotation vector of `first`, then `rotate` (both rotation vectors in the board's frame)."""
    r = camera_fit.rotation(np.asarray(rotate, dtype=np.float64)) @ camera_fit.rotation(np.asarray(first, np.float64))
    return cv2.Rodrigues(r)[0].ravel()


class Localizer:
    """Finds the phone for one Body in one RobotModel."""

    def __init__(self, body, model, settings: LocalizeSettings | None = None):
        self.body = body
        self.model = model
        self.settings = settings or LocalizeSettings()
        self.geometry = model.geometry
        self.k = camera_optics.opencv_intrinsics(body.camera_intrinsics())
        self.pnp = _core.vision.ScreenLocalizer(self.geometry.side, self.k)
        self.extractor = _core.vision.BoardExtractor()
        # The nominal viewing pose's camera, relative to the nominal board: the viewing pose over any
        # board estimate is this camera carried along with the board.
        self.view_in_board = np.linalg.inv(model.nominal_board) @ body.camera_pose(body.home_q)
        self.estimate: PhoneEstimate | None = None
        self.compute_s = self.compute_cpu_s = 0.0

    # ------------------------------------------------------------------ camera model
    @property
    def correction(self) -> np.ndarray:
        return np.eye(4) if self.estimate is None else self.estimate.fit.camera_correction

    def camera_k(self) -> tuple[np.ndarray, float, float]:
        """(K, k1, k2) of the camera as the last fit calibrated it (the believed ones before)."""
        if self.estimate is None:
            return self.k, 0.0, 0.0
        f = self.estimate.fit
        k = self.k.copy()
        k[0, 0] *= f.focal_scale
        k[1, 1] *= f.focal_scale
        k[:2, 2] += f.principal_offset_px
        return k, f.distortion[0], f.distortion[1]

    def predicted_corners(self, q: np.ndarray, board_pose: np.ndarray | None = None) -> np.ndarray:
        """4x2: where the board's TL, TR, BR, BL should appear from joints q."""
        board = self.estimate.board_pose if board_pose is None else board_pose
        k, k1, k2 = self.camera_k()
        return camera_fit.predict(board, self.body.camera_pose(q) @ self.correction, k, self.geometry.side, k1, k2)

    def view_q(self, board_pose: np.ndarray, shift=(0.0, 0.0, 0.0), rotate=(0.0, 0.0, 0.0), roll: float = 0.0,
               seed: np.ndarray | None = None) -> np.ndarray:
        """Joints that put the (calibrated) camera at the viewing pose over `board_pose`, moved by a
        calibration view's shift, rotation about the board's centre and roll. UnreachablePoseError
        when the arm cannot."""
        cam = board_pose @ self.view_in_board
        cam = cam @ camera_fit.transform(np.array([0.0, 0.0, roll]), np.asarray(shift, dtype=np.float64))
        cam = _rotation_about(board_pose[:3, 3], board_pose[:3, :3] @ np.asarray(rotate, dtype=np.float64)) @ cam
        believed = cam @ np.linalg.inv(self.correction)
        return self.body.camera_q(believed, self.body.home_q if seed is None else seed)

    def orbit_q(self, away_px: np.ndarray, angle: float, seed: np.ndarray | None = None,
                board_pose: np.ndarray | None = None) -> np.ndarray:
        """Joints of the viewing pose over `board_pose` (the estimate's by default) turned by `angle` (rad)
        about the board's centre, so that the camera moves towards `away_px` (image px from the board's
        centre at the viewing pose, x right, y down) and stays aimed at the board. ValueError when there
        is no board pose or direction, or the arm cannot reach it (UnreachablePoseError)."""
        board = self.estimate.board_pose if board_pose is None and self.estimate is not None else board_pose
        return self.view_q(board, rotate=self.orbit_rotation(away_px, angle, board), seed=seed)

    def orbit_rotation(self, away_px: np.ndarray, angle: float, board_pose: np.ndarray | None) -> np.ndarray:
        """orbit_q's rotation about the board's centre (a rotation vector in the board's frame, rad)."""
        if board_pose is None:
            raise ValueError("orbit_q: the phone has not been localized")
        away = np.asarray(away_px, dtype=np.float64)
        if away.shape != (2,) or not np.linalg.norm(away) > 0:
            raise ValueError(f"orbit_q: away_px must be a nonzero 2-vector, got {away_px!r}")
        board = np.asarray(board_pose, dtype=np.float64)
        cam = board @ self.view_in_board  # OpenCV's camera frame: x right, y down in the image
        towards = away[0] * cam[:3, 0] + away[1] * cam[:3, 1]
        out = cam[:3, 3] - board[:3, 3]
        axis = np.cross(out / np.linalg.norm(out), towards)
        axis /= np.linalg.norm(axis)
        return board[:3, :3].T @ (float(angle) * axis)

    def viewing_q(self, board_pose: np.ndarray, seed: np.ndarray | None = None, shift=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The viewing pose over `board_pose` (moved by `shift`), or where the arm cannot reach it (a
        phone at the edge of its reach) the first of VIEWING_ALTERNATIVES it reaches. RobotFailure when
        it reaches none."""
        for back, rotate in VIEWING_ALTERNATIVES:
            try:
                return self.view_q(board_pose, np.asarray(shift, dtype=np.float64) + np.array([0.0, 0.0, -back]),
                                   rotate, seed=seed)
            except ValueError:
                continue
        p = board_pose[:3, 3]
        raise RobotFailure(f"phone out of reach: the arm reaches no viewing pose over the board at ({1e3 * p[0]:.0f}, "
                           f"{1e3 * p[1]:.0f}, {1e3 * p[2]:.0f}) mm (tried {len(VIEWING_ALTERNATIVES)})")

    # ------------------------------------------------------------------ one picture
    @staticmethod
    def _clock() -> tuple[float, float]:
        return time.perf_counter(), time.thread_time()

    def _spent(self, t0: tuple[float, float]) -> None:
        """Adds the computing since t0 (wall and this thread's CPU) to the localization's."""
        self.compute_s += time.perf_counter() - t0[0]
        self.compute_cpu_s += time.thread_time() - t0[1]

    def look(self) -> tuple[np.ndarray, object]:
        """(measured joints, extraction) of one picture from where the arm is."""
        rgb = self.body.capture()
        q, _ = self.body.joints()
        t0 = self._clock()
        extraction = self.extractor.extract(rgb, "rgb")
        self._spent(t0)
        return q, extraction

    def oriented(self, q: np.ndarray, corners: np.ndarray) -> np.ndarray:
        """The last picture's board corners (image TL, TR, BR, BL; taken from joints q) renumbered so
        that the board's top and bottom face the phone's page and its sides the phone's edges: the board
        is square, and a phone turned near 45 degrees in the image leaves the extractor's order a
        quarter turn off. The page (bright) runs on 200 CSS px above and below the board, the phone's
        edge lies 20 px beside it: along each side's outward normal, probes from 40 to 220 CSS px out
        say how far the page goes (a probe is page where it is at least PAGE_LEVEL of the page's level,
        the upper quartile of all probes). The direction the page goes furthest in is the board's up or
        down (a glare patch whitens a side's first probes only; the stylus, or the picture's edge, hides
        one of up and down at most). A quarter turn off, of the two quarter turns the one whose board lies
        nearer the phone's nominal orientation is kept."""
        c = np.asarray(corners, dtype=np.float64)
        luma = cv2.cvtColor(self.body.last_image, cv2.COLOR_RGB2GRAY).astype(np.float64)
        unit = np.float32([[0, 0], [1, 0], [1, 1], [0, 1]])
        h = cv2.getPerspectiveTransform(unit, np.float32(c))
        out = np.asarray(PAGE_PROBES_CSS, dtype=np.float64) / self.model.world.layout.board_size
        rays = [[(0.5, -d) for d in out], [(1 + d, 0.5) for d in out], [(0.5, 1 + d) for d in out],
                [(-d, 0.5) for d in out]]  # up, right, down, left in the board's corners' order
        levels = np.full((4, len(out)), np.nan)
        for i, ray in enumerate(rays):
            for j, (x, y) in enumerate(cv2.perspectiveTransform(np.float32([ray]), h)[0]):
                xi, yi = int(round(x)), int(round(y))
                if 2 <= xi < luma.shape[1] - 2 and 2 <= yi < luma.shape[0] - 2:
                    levels[i, j] = luma[yi - 2:yi + 3, xi - 2:xi + 3].mean()
        if np.isnan(levels).all():
            return c
        page = PAGE_LEVEL * np.nanpercentile(levels, 75)
        reach = np.nan_to_num(levels >= page).mean(axis=1)  # the share of each ray on the page
        if max(reach[0], reach[2]) >= max(reach[1], reach[3]):
            return c
        nominal_up = self.model.nominal_board[:3, 1]

        def misalignment(order: np.ndarray) -> float:
            board = self.single_view(q, order)
            return np.inf if board is None else -float(board[:3, 1] @ nominal_up)

        return min((np.roll(c, -1, axis=0), np.roll(c, 1, axis=0)), key=misalignment)

    def single_view(self, q: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
        """The board's pose in the base frame from one picture's corners (image TL = the board's TL)
        and the camera's pose from forward kinematics, or None when PnP cannot explain the corners."""
        t0 = self._clock()
        loc = self.pnp.locate_corners(np.asarray(corners, dtype=np.float64))
        self._spent(t0)
        if not loc.found:
            return None
        return self.body.camera_pose(q) @ self.correction @ np.asarray(loc.board_in_camera)

    # ------------------------------------------------------------------ finding the board
    def _scan_qs(self):
        """Scan poses: the viewing pose over the nominal board raised by scan_height_m, then the same
        over rings of a grid around it, nearest first."""
        s = self.settings
        nominal = self.model.nominal_board
        ring = range(-s.scan_rings, s.scan_rings + 1)
        offsets = [(i, j) for i in ring for j in ring]
        offsets.sort(key=lambda o: (max(abs(o[0]), abs(o[1])), abs(o[0]) + abs(o[1])))
        for i, j in offsets:
            board = nominal.copy()
            board[:3, 3] += s.scan_step_m * (i * nominal[:3, 0] + j * nominal[:3, 1])
            try:
                yield self.view_q(board, shift=(0.0, 0.0, -s.scan_height_m))
            except ValueError:
                continue

    def find(self) -> tuple[np.ndarray, int]:
        """(single-view board pose, scan poses tried): from where the arm is (the viewing pose), else
        by the scan. RobotFailure naming what the camera saw when no pose sees the board."""
        seen: Counter = Counter()
        levels = []
        tried = 0
        for q_target in itertools.chain([None], self._scan_qs()):
            if q_target is not None:
                tried += 1
                self.body.move_clear(q_target)
            q, e = self.look()
            levels.append(float(np.mean(self.body.last_image)))
            if not e.found:
                seen[e.reason or "no board"] += 1
                continue
            board = self.single_view(q, self.oriented(q, e.corners))
            if board is not None:
                return board, tried
            seen["a quadrilateral that no board pose explains"] += 1
        s = self.settings
        what = "; ".join(f"{n}x {r}" for r, n in seen.most_common(3))
        dark = " (the images are dark: is the screen off?)" if max(levels) < 25 else ""
        raise RobotFailure(f"phone not found: the board was in none of {tried + 1} views (the viewing pose and "
                           f"{tried} scan poses up to {100 * s.scan_step_m * s.scan_rings:.0f} cm around the "
                           f"phone's nominal spot); the camera saw: {what}; mean image level "
                           f"{np.mean(levels):.0f}/255{dark}")

    # ------------------------------------------------------------------ the whole procedure
    def locate(self) -> PhoneEstimate:
        """Finds the phone, calibrates, feels the glass; places the model's phone and returns the
        estimate. RobotFailure when the phone cannot be found or the views cannot be explained."""
        self.compute_s = self.compute_cpu_s = 0.0
        self.estimate = None
        board, scanned = self.find()
        try:
            return self._locate(board, scanned)
        finally:
            self.body.clearance_board = None

    def _locate(self, board: np.ndarray, scanned: int) -> PhoneEstimate:
        """locate() from the first estimate `board` (found by find() after `scanned` scan poses)."""
        # The arm's moves between views keep the stylus clear of the glass where each estimate puts it
        # (Body.move_clear), not where the model's phone lies (a phone tilted 13 degrees on a stand and
        # 34 mm off: an 8.9 N drag across it on the way to a calibration view, 25 mm above the model's
        # glass by the robot's own reckoning). The model's phone moves only once the fit is made.
        self.body.clearance_board = board
        # The viewing pose over the first estimate, and a second look from there (or, if the light
        # hides the board there, from a little beside it, else from round the board's centre away from
        # the glare: _look_round_glare).
        seen = []
        round_glare = None  # the turn about the board's centre that took the second look round a glare patch
        glare_away = q_straight = None  # image px from the board's centre to the brightest spot on it, and
        #                                 the joints, at the viewing pose
        for shift in LOOK_AGAIN_SHIFTS:
            try:
                q_view = self.viewing_q(board, shift=shift)
            except RobotFailure as exc:
                seen.append(str(exc))
                continue
            self.body.move_clear(q_view)
            q, e = self.look()
            second = self.single_view(q, self.oriented(q, e.corners)) if e.found else None
            if second is not None:
                break
            seen.append(e.reason if not e.found else "no board pose explains the corners")
            if glare_away is None and not any(shift):
                q_straight = q_view
                glare_away = glare.away_from_glare(self.body.last_image, camera_fit.predict(
                    board, self.body.camera_pose(q), self.k, self.geometry.side))
        else:
            q_view, q, e, second, round_glare = self._look_round_glare(board, glare_away, seen, q_straight)
        board = second
        self.body.clearance_board = board
        single = board.copy()
        views = [camera_fit.View(self.body.camera_pose(q), camera_fit.order_corners(
            e.corners, camera_fit.predict(board, self.body.camera_pose(q), self.k, self.geometry.side)))]
        views += self._calibration_views(board, q_view, round_glare)
        fit = self._fit(views, board, None)
        self.body.clearance_board = fit.board_pose
        contacts = []
        if self.settings.feel_glass:
            contacts = self._feel(fit.board_pose)
            fit = self._fit(views, fit.board_pose, np.array([c.point for c in contacts]))
        self.estimate = PhoneEstimate(board_pose=fit.board_pose, fit=fit, contacts=contacts, views=len(fit.view_rms_px),
                                      scan_poses=scanned, compute_s=self.compute_s, compute_cpu_s=self.compute_cpu_s,
                                      single_view_pose=single,
                                      sag=np.mean([c.sag for c in contacts], axis=0) if contacts else np.zeros(3))
        margin = self.body.settings.press_margin_m * fit.board_pose[:3, 2]
        self.model.place_phone(fit.board_pose, aim=-self.estimate.sag - margin)
        return self.estimate

    def _look_round_glare(self, board: np.ndarray, away: np.ndarray | None, seen: list[str], seed: np.ndarray):
        """The second look where neither the viewing pose over the first estimate nor the shifts beside it
        found the board: a glare patch over it (a lamp nearly overhead mirrors in the glass right under a
        camera straight above the board; a `hard` patch whitens some 40 mm round its centre, and moves a
        2 cm shift's 2 cm). The camera goes round the board's centre towards the brightest spot seen on
        it, GLARE_ORBIT_STEP_RAD a step up to GLARE_ORBIT_MAX_RAD, and the patch slides off the board
        the other way in the image. (joints, joints, extraction, single-view board pose, the turn about the
        board's centre as a rotation vector in its frame), or RobotFailure naming what each look saw."""
        if away is not None and np.linalg.norm(away) > 0:
            # Towards the patch first; where the arm cannot go that way (a phone at the edge of its
            # reach), or the patch lies near the board's centre, a quarter turn either side, then back.
            turns = [np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ away
                     for a in (0.0, np.pi / 2, -np.pi / 2, np.pi)]
            unreachable = 0
            for k in range(1, int(round(GLARE_ORBIT_MAX_RAD / GLARE_ORBIT_STEP_RAD)) + 1):
                for towards in turns:
                    try:
                        rotate = self.orbit_rotation(towards, k * GLARE_ORBIT_STEP_RAD, board)
                        q_view = self.view_q(board, rotate=rotate, seed=seed)
                        self.body.move_clear(q_view)
                    except (ValueError, NoClearPath):
                        unreachable += 1
                        continue
                    q, e = self.look()
                    second = self.single_view(q, self.oriented(q, e.corners)) if e.found else None
                    if second is not None:
                        return q_view, q, e, second, rotate
                    seen.append(e.reason if not e.found else "no board pose explains the corners")
            if unreachable:
                seen.append(f"{unreachable} of the poses round it out of reach")
        raise RobotFailure(f"phone lost: the board was seen, but not from the viewing pose over it, beside it nor "
                           f"round it ({'; '.join(seen)})")

    def _calibration_views(self, board: np.ndarray, q_view: np.ndarray,
                           round_glare: np.ndarray | None = None) -> list[camera_fit.View]:
        """The calibration views' pictures (a view the arm cannot reach, or whose picture shows no board
        where the estimate puts it, gives way to its alternative, if any; where the second look had to go
        round a glare patch, `round_glare`, then to both taken from there: the rolled view, from straight
        over the board, has the patch where the viewing pose had it, and without it the fit cannot tell
        the camera's mount offset from the board's position, by millimetres)."""
        out = []
        for view in CALIBRATION_VIEWS:
            alternative = ALTERNATIVE_VIEWS.get(view[0])
            tries = [view] + ([alternative] if alternative else [])
            if round_glare is not None:
                tries += [(name, shift, _turned(rotate, round_glare), roll) for name, shift, rotate, roll in tries]
            for _, shift, rotate, roll in tries:
                try:
                    q_target = self.view_q(board, shift, rotate, roll, seed=q_view)
                except ValueError:
                    continue
                try:
                    self.body.move_clear(q_target)
                except NoClearPath:
                    continue  # this view would take the stylus into the glass: its alternative, or none
                q, e = self.look()
                if not e.found:
                    q, e = self._look_beside_glare(board, q, e, shift, rotate, roll, q_view)
                if not e.found:
                    continue
                camera = self.body.camera_pose(q)
                predicted = camera_fit.predict(board, camera, self.k, self.geometry.side)
                corners = camera_fit.order_corners(e.corners, predicted)
                if np.max(np.linalg.norm(corners - predicted, axis=1)) < 40.0:
                    out.append(camera_fit.View(camera, corners))
                    break
        self.body.move_clear(q_view)
        return out

    def _look_beside_glare(self, board, q, unseen, shift, rotate, roll, q_view):
        """A view that did not find the board, taken again with the camera moved GLARE_SHIFT_M away from
        the brightest spot where the board should be (a glare patch that whitened its outline slides
        off it): (joints, reading), or (q, unseen) -- the picture that did not find it -- when there is no
        way to look beside it."""
        k, k1, k2 = self.camera_k()
        expected = camera_fit.predict(board, self.body.camera_pose(q), k, self.geometry.side, k1, k2)
        away = glare.away_from_glare(self.body.last_image, expected)
        if away is None or not np.linalg.norm(away) > 0:
            return q, unseen
        d = GLARE_SHIFT_M * away / np.linalg.norm(away)  # the camera's frame: x right, y down in the image
        try:
            q_target = self.view_q(board, np.asarray(shift) + np.array([d[0], d[1], 0.0]), rotate, roll, seed=q_view)
            self.body.move_clear(q_target)
        except (ValueError, NoClearPath):
            return q, unseen
        return self.look()

    def _fit(self, views, board0, touches) -> camera_fit.Fit:
        """One fit of the views (and touches); while the corners disagree, the view that disagrees
        most is left out (a picture whose corners a glare patch pulled), down to MIN_FIT_VIEWS."""
        views = list(views)
        while True:
            t0 = self._clock()
            fit = camera_fit.fit(views, self.k, self.geometry.side, board0, touches, fit_camera=len(views) >= 5)
            self._spent(t0)
            if fit.rms_px <= self.settings.max_fit_rms_px or len(views) <= MIN_FIT_VIEWS:
                break
            views.pop(int(np.argmax(fit.view_rms_px)))
        if fit.rms_px > self.settings.max_fit_rms_px:
            raise RobotFailure(f"phone localization: {len(views)} views of the board do not agree (corner residual "
                               f"{fit.rms_px:.2f} px rms)")
        return fit

    def _feel(self, board: np.ndarray) -> list:
        """The glass felt at TOUCH_POINTS_PX of the board estimate (or, where the arm reaches one only
        at the edge of its reach, at the first of its TOUCH_ALTERNATIVES_PX it reaches well, else the
        nearest of TOUCH_FALLBACK_PX), each point corrected by the touch's own offset (`touch_offset`).
        RobotFailure when the arm reaches none of them well."""
        normal = board[:3, 2]
        offset = self.touch_offset()
        out, felt = [], []
        for primary, alternatives in zip(TOUCH_POINTS_PX, TOUCH_ALTERNATIVES_PX):
            px = self._touch_point(board, normal, primary, alternatives, felt)
            felt.append(px)
            contact = touch.feel(self.body, self.geometry.point(board, *px), normal, self.settings.touch)
            contact.point = contact.point - offset * normal
            out.append(contact)
        return out

    def _touch_point(self, board, normal, primary, alternatives, felt) -> tuple[float, float]:
        """The screen pixel to feel in place of `primary`: it, or the first of `alternatives`, or the
        nearest fallback far enough from the pixels already `felt`, that the arm reaches well."""
        def reached(px) -> bool:
            return touch.reachable(self.body, self.geometry.point(board, *px), normal, self.settings.touch)

        for px in (primary, *alternatives):
            if reached(px):
                return px
        spread = [px for px in TOUCH_FALLBACK_PX
                  if all(np.hypot(px[0] - f[0], px[1] - f[1]) >= TOUCH_SPREAD_PX for f in felt)]
        for px in sorted(spread, key=lambda p: np.hypot(p[0] - primary[0], p[1] - primary[1])):
            if reached(px):
                return px
        raise RobotFailure(f"phone localization: the arm reaches no point of the page near screen pixel "
                           f"({primary[0]:.0f}, {primary[1]:.0f}) well enough to feel the glass there (the "
                           f"phone lies at the edge of its reach)")

    def touch_offset(self) -> float:
        """How far (m, along the normal) a felt point lies from the glass when the procedure runs on the
        robot's own model, where it knows the glass exactly: the contact's compliance does not
        extrapolate to zero force exactly at the surface. Measured once per model, by the same
        procedure on the model's own arm."""
        if self.model.touch_offset is None:
            arm = Body(self.model.world, self.model, self.body.settings)
            board = self.geometry.board_pose(self.model.screen)
            x, y = TOUCH_POINTS_PX[0]
            point = self.geometry.point(board, x, y)
            contact = touch.feel(arm, point, board[:3, 2], self.settings.touch)
            self.model.touch_offset = float((contact.point - point) @ board[:3, 2])
        return self.model.touch_offset

    # ------------------------------------------------------------------ during the game
    def refeel(self, min_shift_m: float = 0.00015) -> float:
        """Feels the glass again at the board's centre (a tap, no gesture) and, when it lies more than
        min_shift_m off the estimate along the normal, moves the estimate and the model's phone by
        that much (the swipes are planned anew). The shift (m, along the normal; 0.0 when left alone).
        After a swipe the board ignored: the estimate's plane, from three touches beside the board,
        may lie a few tenths of a millimetre off under it, enough for a short swipe to miss the glass
        or to press so hard that the stylus sticks.
        One tap is not trusted to move the estimate: a tap that says it lies off is felt again, and
        the estimate moves by the two taps' mean when they agree within min_shift_m, else by the
        median of three (a single bad tap, 0.7 mm high at `hard`, would make every later swipe of the
        move miss the glass)."""
        est = self.estimate
        board = est.board_pose
        normal = board[:3, 2]
        x0, y0, x1, y1 = self.model.world.layout.board_px
        point = self.geometry.point(board, (x0 + x1) / 2, (y0 + y1) / 2)

        def tap() -> float:
            contact = touch.feel(self.body, point, normal, self.settings.touch)
            return float((contact.point - self.touch_offset() * normal - point) @ normal)

        taps = [tap()]
        if abs(taps[0]) <= min_shift_m:
            return 0.0
        taps.append(tap())
        if abs(taps[1] - taps[0]) <= min_shift_m:
            shift = 0.5 * (taps[0] + taps[1])
        else:
            taps.append(tap())
            shift = float(np.median(taps))
        if abs(shift) <= min_shift_m:
            return 0.0
        moved = board.copy()
        moved[:3, 3] += shift * normal
        est.board_pose = moved
        margin = self.body.settings.press_margin_m * normal
        self.model.place_phone(moved, aim=-est.sag - margin)
        return shift

    def moved(self, q: np.ndarray, corners: np.ndarray) -> float:
        """How far (px, the largest corner) a reading's board corners lie from where the estimate puts
        them; above settings.moved_px the board has moved."""
        predicted = self.predicted_corners(q)
        ordered = camera_fit.order_corners(corners, predicted)
        return float(np.max(np.linalg.norm(ordered - predicted, axis=1)))
