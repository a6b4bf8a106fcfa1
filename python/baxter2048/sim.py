"""The MuJoCo world: Baxter's right arm with a stylus, a phone on a table, its touchscreen and cameras.

    from baxter2048 import sim, game
    world = sim.World(game=game.Game(seed=0))
    world.set_qpos(sim.VIEWING_Q)            # the hand camera sees the whole screen
    image = world.hand_image()               # H x W x 3 uint8 RGB
    world.step(250, ctrl=q_target)           # physics; swipes on the screen move the game

The game is stepped only by gestures the touchscreen registered from real contacts: `step` hands
each new touch to `apply_touches` (and so does anything else that steps the C++ world, e.g.
control.SwipeController.execute); the phone's app (app.PhoneApp) shows each move, and the screen
texture is redrawn at the next render whenever the app's picture has changed.
MuJoCo warnings (instability, bad numbers, full contact buffers) raise `MujocoError` with MuJoCo's text.

A `reality.Reality` (None: the ideal world, exactly as without one) makes the world differ from what
the robot believes: the phone lies at its drawn offset (`phone_pose`), the hand camera sits at its true
mount, `hand_image()` is the pinhole render seen through the true camera and light
(camera_optics.CameraModel: intrinsics, distortion, light, glare, blur, exposure, noise), the ambient
light and the screen's brightness are the drawn ones, and the app (app.PhoneApp) animates its moves and
shows banners; the screen texture is redrawn at render time when the app's picture has changed. The
true arm and glass (world_body: the links' masses and centres of mass, joint damping, servo gains,
Baxter's 100 Hz joint loop with its latency, backlash and encoder noise, the stylus tip's contact and
the glass's friction) differ from the model while the gravity compensation and `servo_gains` keep the
model's figures; the touchscreen reports like a phone's panel (rate, latency, jitter, threshold, lost
and split touches: `touch_events()`).

Faults (faults.py, `FAULT_CLASSES`): `between_moves()` injects the world's FaultPlan's fault for the
next move (the reality's faults.rate: Reality.with_faults), `inject(fault_class)` one now;
`fault_counts()` and `fault_log` are the referee's. A lost frame makes `hand_image()` raise `FrameLost`.

The ground-truth fence: inside `with world.robot_side():` whatever a real Baxter could not know -- the
game, the phone's and the screen's poses, the screen's frame, the touch log, the camera poses and the
drawn reality -- raises `GroundTruthError`; stepping, gestures reaching the game, the display and the
hand camera's image keep working. `with world.referee():` lifts the fence for the report's truth.
A World is used by one thread at a time: a call from a second thread while one is inside the C++
world raises `ConcurrentUseError` (never a crash).
"""

from __future__ import annotations

import math
import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from baxter2048 import _core, _paths, camera_optics, display, game, placement, world_body
from baxter2048 import app as app_mod
from baxter2048 import faults as faults_mod
from baxter2048 import reality as reality_mod
from baxter2048.faults import FAULT_CLASSES as FAULT_CLASSES  # re-exported: sim.FAULT_CLASSES ...
from baxter2048.faults import FaultPlan as FaultPlan
from baxter2048.faults import FrameLost as FrameLost
from baxter2048.placement import brightness_lut as brightness_lut
from baxter2048.placement import mount_offset as mount_offset
from baxter2048.placement import phone_pose as phone_pose

_sim = _core.sim
MujocoError = _sim.MujocoError
ConcurrentUseError = _sim.ConcurrentUseError  # a World called from a second thread while one is inside it
gesture_of = _sim.gesture_of
Touch = _sim.Touch  # one touch: index (in the touch log), time_down/up, x/y_down/up (px), peak_force, gesture, ...
TouchscreenConfig = _sim.TouchscreenConfig
ScreenFrame = _sim.ScreenFrame

SCENE = _paths.scene()  # the package data in a wheel, urdf/ in a checkout
ARM_JOINTS = ("right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2")
GESTURES = game.ACTIONS  # a touch's gesture g >= 0 is the direction GESTURES[g]
HAND_CAMERA = "right_hand_camera"
OVERVIEW_CAMERA = "overview"
# Baxter's cuff camera in its 640 x 400 mode (16:10; fovy 52.7 deg in the scene, see make_scene.py).
HAND_CAMERA_SIZE = (640, 400)
EXPOSURE_EV_LIMIT = 4.0  # the hand camera's exposure compensation, either way (its gain spans 1/16-16)
# Viewing pose: the hand camera 17 cm above the screen's centre looking straight down, the screen
# upright in the image (its top at the image's top), the whole screen in view; found by IK on the
# scene (tests/python/test_sim.py::test_viewing_pose_sees_the_whole_screen checks it).
VIEWING_Q = np.asarray(_sim.viewing_qpos())  # cpp/sim/world.h viewing_qpos(), the one definition
TIMESTEP = 0.002
# The phone's parts in the scene (scripts/make_scene.py): poses of these are the world's ground truth.
PHONE_BODIES = frozenset({"phone"})
PHONE_GEOMS = frozenset({"phone_body", "screen", "bezel_top", "bezel_bottom", "bezel_right", "bezel_left",
                         "screen_display"})


class GroundTruthError(RuntimeError):
    """The robot's side read what only the world knows (inside World.robot_side())."""


class _Sealed(list):
    """The touches a step made, seen from inside the fence: empty, and reading it raises."""

    def _deny(self, *_):
        raise GroundTruthError("the touches a step made are the world's ground truth (the touch log); "
                               "the robot side may not read them")

    __iter__ = __len__ = __getitem__ = __bool__ = __contains__ = __eq__ = __add__ = __radd__ = __iadd__ = _deny
    __hash__ = None


# Fields CameraModel applies; the world passes renders through it only when one differs from ideal.
_OPTICS = tuple((f.group, f.name, f.ideal) for f in reality_mod.FIELDS if f.applied_by == "camera_optics")


def scene_path(scene=None) -> Path:
    """The scene file: `scene`, else $BAXTER2048_SCENE, else the project's urdf/scene.xml."""
    p = Path(scene) if scene is not None else Path(os.environ.get("BAXTER2048_SCENE", SCENE))
    if not p.exists():
        raise FileNotFoundError(f"MuJoCo scene {p} not found (generate it: python scripts/make_scene.py)")
    return p


class World:
    """baxter2048's MuJoCo world (numpy in, numpy out); wraps the C++ World of cpp/sim. `reality`: a
    reality.Reality the world applies (None: the ideal world); `faults`: the FaultPlan of
    between_moves (None: the reality's, faults.rate a move)."""

    def __init__(self, scene=None, game=None, layout: display.Layout = display.LAYOUT, reality=None,
                 faults: FaultPlan | None = None):
        if reality is not None and not isinstance(reality, reality_mod.Reality):
            raise TypeError(f"reality must be a baxter2048.reality.Reality or None, got {type(reality).__name__}")
        self.scene = scene_path(scene)
        self._reality = reality
        self._w = _sim.World(str(self.scene))
        self.layout = layout
        if tuple(self._w.screen_size) != layout.size_px:
            raise ValueError(f"display layout is {layout.size_px} px but the scene's screen texture is "
                             f"{tuple(self._w.screen_size)} px")
        self.configure_touchscreen(board=layout.board_px, pixels_per_css_pixel=layout.pixel_ratio)
        self._fenced = False
        self._game = None
        self._moves: list[tuple[int, int, bool, int]] = []  # (touch index, action, moved, gain)
        self._applied = 0  # touches [0, _applied) have been offered to the game
        self._app = app_mod.PhoneApp.from_reality(reality, layout)
        self._pinned = False  # set_screen's picture stays until show_game() or a move
        self._shown = None    # the app's picture_key on the texture now
        self._lut = brightness_lut(reality.light.screen_brightness) if reality is not None else None
        self._optics = reality is not None and any(reality.group(g)[n] != v for g, n, v in _OPTICS)
        self._cameras: dict[tuple[int, int], camera_optics.CameraModel] = {}
        self._exposure_ev = 0.0  # the hand camera's exposure compensation (set_exposure_ev)
        self._gains = np.array(self._w.servo_gains)  # the model's, before the true body's
        if reality is not None:
            placement.place(self._w, reality, HAND_CAMERA)
            world_body.apply(self._w, reality)
        self._faults = faults_mod.WorldFaults(self._w, self._app, reality, faults)
        self.attach_game(game)

    @property
    def core(self):
        """The C++ World (baxter2048._core.sim.World) for bindings that work on the same model (the
        fence does not cover it: bindings take it to execute swipes)."""
        return self._w

    # ---------------------------------------------------------------- the ground-truth fence
    @contextmanager
    def robot_side(self):
        """Inside: the ground-truth accessors raise GroundTruthError (see the module doc)."""
        before, self._fenced = self._fenced, True
        try:
            yield self
        finally:
            self._fenced = before

    @contextmanager
    def referee(self):
        """Inside: the fence is lifted (for the referee's report; nothing read here may reach the loop)."""
        before, self._fenced = self._fenced, False
        try:
            yield self
        finally:
            self._fenced = before

    @property
    def fenced(self) -> bool:
        """True inside robot_side() (and not inside a referee() within it)."""
        return self._fenced

    def _truth(self, accessor: str) -> None:
        if self._fenced:
            raise GroundTruthError(f"{accessor} is the world's ground truth; the robot side may not read it")

    @property
    def reality(self):
        """The drawn reality.Reality this world applies (None: the ideal world; ground truth)."""
        self._truth("World.reality")
        return self._reality

    @property
    def game(self):
        """The game on the phone (ground truth)."""
        self._truth("World.game")
        return self._game

    @property
    def moves(self) -> list[tuple[int, int, bool, int]]:
        """(touch index, action, moved, gain) of every gesture the game received (ground truth)."""
        self._truth("World.moves")
        return self._moves

    def _touches_out(self, touches: list):
        return _Sealed() if self._fenced else touches

    # ---------------------------------------------------------------- the game on the phone
    def attach_game(self, game) -> None:
        """Show `game` (a baxter2048.game.Game, or None for a blank game screen) on the phone."""
        self._game = game
        self._applied = self._w.touch_count
        board, score, over = (game.board, game.score, game.over) if game is not None else (np.zeros((4, 4), np.int64),
                                                                                          0, False)
        self._app.show(board, score, over)
        self._pinned, self._shown = False, None

    def show_game(self) -> None:
        """The screen shows the app again (after set_screen); a game changed other than by gestures is
        shown as it is now, settled (an empty board if there is none). Drawn at the next render."""
        g = self._game
        board, score, over = (g.board, g.score, g.over) if g is not None else (np.zeros((4, 4), np.int64), 0, False)
        if not self._app.showing(board, score, over):
            self._app.show(board, score, over)
        self._pinned, self._shown = False, None

    def set_screen(self, rgb) -> None:
        """Shows this picture (H x W x 3 uint8 at the screen's pixel size) instead of the app's until
        show_game() or the next move."""
        self._upload(rgb)
        self._pinned = True

    def _upload(self, rgb) -> None:  # the brightness table, if any, looked up in C++ where the picture changed
        self._w.set_screen_texture(np.ascontiguousarray(rgb, dtype=np.uint8), self._lut)

    def _refresh_screen(self) -> None:
        """Before a render: the app's picture at the world's time, uploaded only when it changed."""
        t = self._w.time
        if not self._pinned and (key := self._app.picture_key(t)) != self._shown:
            self._upload(self._app.draw(t))
            self._shown = key

    def apply_gesture(self, touch: Touch) -> tuple[bool, int] | None:
        """Offers the next registered touch to the game: its gesture (if any) steps the game and the
        screen is redrawn when the game changed. Returns (moved, gain), or None for a touch without a
        gesture. Only touches from this world's touchscreen log, in order, are accepted."""
        self._truth("World.apply_gesture")
        log = self._w.touches(touch.index)[:1] if 0 <= touch.index < self._w.touch_count else []
        if not log or log[0] != touch:
            raise ValueError(f"touch {touch.index} is not a touch registered by this world's touchscreen")
        if touch.index != self._applied:
            raise ValueError(f"touch {touch.index} is out of order: the next touch to apply is {self._applied}")
        self._applied += 1
        if touch.gesture < 0 or self._game is None:
            return None
        if self._game.over:
            return (False, 0)
        fault = self._faults.on_gesture(touch.time_up)
        if fault == "ignore":  # the app is frozen
            return (False, 0)
        before = self._game.board
        moved, gain = self._move(touch)
        if fault == "twice":
            again, more = self._move(touch) if not self._game.over else (False, 0)
            # A second application that moved nothing, or left a board one application gives, leaves no trace.
            self._faults.applied_twice(again, faults_mod.looks_once(before, self._game.board))
            moved, gain = moved or again, gain + more
        return moved, gain

    def _move(self, touch: Touch) -> tuple[bool, int]:
        before = self._game.board
        moved, gain = self._game.step(touch.gesture)
        self._moves.append((touch.index, touch.gesture, bool(moved), int(gain)))
        if moved:
            g = self._game
            self._app.move(touch.time_up, before, touch.gesture, g.board, g.score, g.over)
            self._pinned = False
        return bool(moved), int(gain)

    def apply_touches(self) -> list[Touch]:
        """Hands every touch the touchscreen registered since the last call (or since the game was
        attached) to the game, in order (apply_gesture); returns them. Whatever steps the C++ world
        (`core`) directly calls this afterwards, as `step` does. Inside robot_side() the touches are
        applied all the same, and what comes back may not be read."""
        new = self._w.touches(self._applied)
        with self.referee():
            for t in new:
                self.apply_gesture(t)
        if self._faults.waiting:
            self._faults.sync()
        return self._touches_out(new)

    # ---------------------------------------------------------------- physics
    def step(self, n: int = 1, ctrl=None) -> list[Touch]:
        """Advances n timesteps (2 ms each), holding `ctrl` (7 joint targets) if given, then applies
        the gestures of touches completed meanwhile. Returns those touches (inside robot_side(): a list
        that may not be read -- the touch log is the world's truth)."""
        if ctrl is not None:
            self._w.set_ctrl(np.asarray(ctrl, dtype=np.float64))
        self._w.step(int(n))
        with self.referee():
            touches = self.apply_touches()
        return self._touches_out(touches)

    def follow(self, ctrl_trajectory, substeps: int = 6, encoders: list | None = None) -> list[Touch]:
        """Plays a T x 7 array of joint targets, each held for `substeps` steps (12 ms knots by default),
        then applies the gestures of the touches completed meanwhile, as `step` does (each in its turn
        and at its own time: nothing the physics does depends on the game). `encoders`: a list that
        gets the arm's joint encoders after each knot (the first 7 of `qpos`, as it reads them)."""
        traj = np.asarray(ctrl_trajectory, dtype=np.float64)
        if traj.ndim != 2 or traj.shape[1] != self.nu:
            raise ValueError(f"ctrl_trajectory must be T x {self.nu}, got shape {traj.shape}")
        w = self._w
        for u in traj:
            w.set_ctrl(u)
            w.step(int(substeps))
            if encoders is not None:
                encoders.append(np.array(self._state()[1][:7], dtype=np.float64))
        with self.referee():
            touches = self.apply_touches()
        return self._touches_out(touches)

    @property
    def nq(self) -> int:
        return self._w.nq

    @property
    def nu(self) -> int:
        return self._w.nu

    @property
    def timestep(self) -> float:
        return self._w.timestep

    @property
    def time(self) -> float:
        return self._w.time

    def _state(self):
        """(time, qpos, qvel, ctrl): inside robot_side() as the joint encoders read them (the true
        arm's noise), else the truth; ctrl is the command either way."""
        return self._w.measured_state() if self._fenced else self._w.get_state()

    @property
    def qpos(self) -> np.ndarray:
        return self._state()[1]

    @property
    def qvel(self) -> np.ndarray:
        return self._state()[2]

    @property
    def ctrl(self) -> np.ndarray:
        """The joint commands (what the servos hold once Baxter's joint loop has passed them on)."""
        return self._state()[3]

    @property
    def ctrl_range(self) -> np.ndarray:
        """nu x 2: the joint limits, which are also the servo targets' range."""
        return self._w.ctrl_range

    @property
    def servo_gains(self) -> np.ndarray:
        """nu x 2: (kp, kv) of each joint's position servo, torque = kp (ctrl - q) - kv qdot: the model's
        (the true arm's differ by body.servo_scale: core.servo_gains)."""
        return self._gains.copy()

    @property
    def joint_names(self) -> list[str]:
        return list(self._w.actuator_names)

    def get_state(self) -> dict:
        """{"time", "qpos", "qvel", "ctrl"} (inside robot_side(): as the encoders read them)."""
        t, q, v, u = self._state()
        return {"time": t, "qpos": q, "qvel": v, "ctrl": u}

    def set_state(self, state: dict) -> None:
        self._w.set_state(float(state["time"]), np.asarray(state["qpos"], np.float64),
                          np.asarray(state["qvel"], np.float64), np.asarray(state["ctrl"], np.float64))

    def set_qpos(self, q) -> None:
        """Puts the arm at q at rest, with the servos holding it there."""
        self._w.set_qpos(np.asarray(q, dtype=np.float64))

    def reset(self) -> None:
        """Back to t = 0 and q = 0; clears the touch log (the game is kept, its screen settled)."""
        self._w.reset()
        self._applied = 0
        self._app.settle()

    # ---------------------------------------------------------------- poses, cameras, rendering
    def body_pose(self, body: str) -> np.ndarray:
        """4x4 pose of a body in the world frame (the phone's: ground truth)."""
        if body in PHONE_BODIES:
            self._truth(f"body_pose({body!r})")
        return self._w.body_pose(body)

    def geom_pose(self, geom: str) -> np.ndarray:
        """4x4 pose of a geom in the world frame (the phone's, the screen's, the glass's: ground truth)."""
        if geom in PHONE_GEOMS:
            self._truth(f"geom_pose({geom!r})")
        return self._w.geom_pose(geom)

    def set_body_pose(self, body: str, pose) -> None:
        """Places a body without joints (the phone; its screen and glass follow) at a 4x4 pose in the
        world frame; poses, contacts and renders follow at once. ValueError for an unknown body, one
        with joints, or a pose that is not a rigid transform."""
        self._w.set_body_pose(str(body), np.asarray(pose, dtype=np.float64))

    def camera_pose(self, camera: str = HAND_CAMERA) -> np.ndarray:
        """4x4 pose of a MuJoCo camera frame (it looks along its -z, image up = its +y): the true pose
        (ground truth; the robot has its own FK and calibration)."""
        self._truth(f"camera_pose({camera!r})")
        return self._w.camera_pose(camera)

    def camera_intrinsics(self, camera: str = HAND_CAMERA, width: int = HAND_CAMERA_SIZE[0],
                          height: int = HAND_CAMERA_SIZE[1]) -> np.ndarray:
        """The scene's pinhole K (the intrinsics the robot believes; the true camera may differ)."""
        return self._w.camera_intrinsics(camera, int(width), int(height))

    @property
    def camera_names(self) -> list[str]:
        return list(self._w.camera_names)

    def render(self, camera: str = OVERVIEW_CAMERA, width: int = 640, height: int = 480) -> np.ndarray:
        """H x W x 3 uint8 RGB image from a camera (row 0 at the top): the simulator's pinhole render.
        Inside robot_side() only hand_image() is the robot's (a third-person view is ground truth)."""
        self._truth(f"render({camera!r})")
        self._refresh_screen()
        return self._w.render(camera, int(width), int(height))

    def hand_image(self, width: int = HAND_CAMERA_SIZE[0], height: int = HAND_CAMERA_SIZE[1]) -> np.ndarray:
        """What the hand camera records (H x W x 3 uint8 RGB): the pinhole render, through the true
        camera and light of the world's reality (the principal point offsets are in pixels of the size
        asked for). FrameLost (a RuntimeError) when an injected frame_lost takes this frame."""
        width, height = int(width), int(height)
        self._faults.take_frame(self._w.time)
        self._refresh_screen()
        rgb = self._w.render(HAND_CAMERA, width, height)
        if not self._optics:
            return rgb
        cam = self._cameras.get((width, height))
        if cam is None:
            k = self._w.camera_intrinsics(HAND_CAMERA, width, height)
            cam = self._cameras[(width, height)] = camera_optics.CameraModel(self._reality, k, (width, height))
        pose, screen = self._w.camera_pose(HAND_CAMERA), self._w.screen_frame
        return cam.see(rgb, camera_pose=pose, screen=screen,
                       image_velocity_px_s=self._image_velocity(cam.k, pose, screen.center),
                       exposure_ev=self._exposure_ev)

    @property
    def exposure_ev(self) -> float:
        """The hand camera's exposure compensation in EV (0: its auto-exposure as it meters)."""
        return self._exposure_ev

    def set_exposure_ev(self, ev: float) -> None:
        """Sets the hand camera's exposure compensation: its auto-exposure's gain times 2^ev, in
        [-EXPOSURE_EV_LIMIT, EXPOSURE_EV_LIMIT]. A setting of the camera (a real one has it), not the
        world's truth: the robot side may call it. A camera of the ideal world (exact, no optics drawn)
        has no auto-exposure and ignores it."""
        ev = float(ev)
        if not math.isfinite(ev) or abs(ev) > EXPOSURE_EV_LIMIT:
            raise ValueError(f"exposure compensation must be a finite EV in [-{EXPOSURE_EV_LIMIT:g}, "
                             f"{EXPOSURE_EV_LIMIT:g}], got {ev}")
        self._exposure_ev = ev

    def _image_velocity(self, k, pose, point) -> tuple[float, float]:
        """px/s at which `point` (the screen's centre) moves across the hand camera's image now."""
        v = np.asarray(self._w.camera_velocity(HAND_CAMERA))
        r = pose[:3, :3] @ camera_optics.MUJOCO_TO_OPENCV[:3, :3]  # OpenCV's camera axes in the world
        d = np.asarray(point) - pose[:3, 3]
        p, dp = r.T @ d, -r.T @ (np.cross(v[3:], d) + v[:3])
        if p[2] <= 1e-6:
            return (0.0, 0.0)
        return (float(k[0, 0] * (dp[0] * p[2] - p[0] * dp[2]) / p[2] ** 2),
                float(k[1, 1] * (dp[1] * p[2] - p[1] * dp[2]) / p[2] ** 2))

    @property
    def render_backend(self) -> str:
        return self._w.render_backend

    # ---------------------------------------------------------------- faults
    def between_moves(self) -> str | None:
        """Between two moves: the world's FaultPlan draws this move's fault, if any, and injects it.
        Returns its class or None (inside robot_side(): None always -- what was injected is ground
        truth)."""
        c = self._faults.between_moves()
        return None if self._fenced else c

    def inject(self, fault_class: str, rng: np.random.Generator | None = None) -> dict | None:
        """Injects a fault of `fault_class` (one of FAULT_CLASSES; ValueError naming another) now, its
        figures drawn from `rng` (None: the world's "fault_effects" stream). Returns its log entry (None
        inside robot_side())."""
        entry = self._faults.inject(fault_class, rng)
        return None if self._fenced else dict(entry)

    def fault_counts(self) -> dict[str, dict[str, int]]:
        """{class: {"injected": n, "took_effect": n}} of every class (ground truth)."""
        self._truth("fault_counts()")
        return self._faults.counts()

    @property
    def fault_log(self) -> list[dict]:
        """One dict a fault injected: class, time, its drawn figures, effect_at (ground truth)."""
        self._truth("World.fault_log")
        self._faults.sync()
        return [{k: v for k, v in e.items() if not k.startswith("_")} for e in self._faults.log]

    # ---------------------------------------------------------------- the touchscreen
    def touch_events(self) -> dict[str, int]:
        """What the panel did to touches since the log was cleared: {"dropped", "split", "fault_dropped"}
        (ground truth)."""
        self._truth("touch_events()")
        return self._w.touch_events()

    def dropped_touches(self) -> list[Touch]:
        """The touches the panel lost (never in the log; ground truth)."""
        self._truth("dropped_touches()")
        return self._w.dropped_touches()

    @property
    def screen_size(self) -> tuple[int, int]:
        return tuple(self._w.screen_size)

    @property
    def touching(self) -> bool:
        """The touchscreen senses a touch now (ground truth)."""
        self._truth("World.touching")
        return self._w.touching

    def touches(self, start: int = 0) -> list[Touch]:
        """The touch log from index `start` on (ground truth)."""
        self._truth("touches()")
        return self._w.touches(int(start))

    def touch_samples(self) -> np.ndarray:
        """N x 4: time (s), x, y (screen px), normal force (N) of every physics step in contact (ground truth)."""
        self._truth("touch_samples()")
        return self._w.touch_samples()

    def touch_config(self) -> TouchscreenConfig:
        """The touchscreen's settings (a copy)."""
        return self._w.touch_config

    def configure_touchscreen(self, **settings) -> None:
        """Sets TouchscreenConfig fields by name: down_force, up_force, unsafe_force (N),
        pixels_per_css_pixel, swipe_threshold_css, board (x0, y0, x1, y1) or board_x0 .. board_y1."""
        config = self._w.touch_config
        for key, value in settings.items():
            if not isinstance(getattr(TouchscreenConfig, key, None), property):
                known = ", ".join(k for k, v in vars(TouchscreenConfig).items() if isinstance(v, property))
                raise ValueError(f"unknown touchscreen setting {key!r} (known: {known})")
            setattr(config, key, value)
        self._w.touch_config = config

    def clear_touch_log(self) -> None:
        self._w.clear_touch_log()
        self._applied = 0

    @property
    def screen_frame(self) -> ScreenFrame:
        """The screen's true pose, size and pixel grid now (pixels <-> world both ways; ground truth)."""
        self._truth("World.screen_frame")
        return self._w.screen_frame

    def world_to_pixel(self, point) -> tuple[float, float]:
        """A world point projected onto the screen, in screen pixels (not clipped)."""
        x, y = self.screen_frame.world_to_pixel(np.asarray(point, dtype=np.float64))
        return float(x), float(y)

    def pixel_to_world(self, x: float, y: float) -> np.ndarray:
        """The point on the glass's surface under screen pixel (x, y)."""
        return self.screen_frame.pixel_to_world(np.array([x, y], dtype=np.float64))
