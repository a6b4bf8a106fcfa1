"""The MuJoCo world: Baxter's right arm with a stylus, a phone on a table, its touchscreen and cameras.

    from baxter2048 import sim, game
    world = sim.World(game=game.Game(seed=0))
    world.set_qpos(sim.VIEWING_Q)            # the hand camera sees the whole screen
    image = world.hand_image()               # H x W x 3 uint8 RGB
    world.step(250, ctrl=q_target)           # physics; swipes on the screen move the game

The game is stepped only by gestures the touchscreen registered from real contacts: `step` hands
each new touch to `apply_touches` (and so does anything else that steps the C++ world, e.g.
control.SwipeController.execute), and the screen texture is redrawn whenever the game changes.
MuJoCo warnings (instability, bad numbers, full contact buffers) raise `MujocoError` with MuJoCo's text.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from baxter2048 import _core, display, game

_sim = _core.sim
MujocoError = _sim.MujocoError
gesture_of = _sim.gesture_of
Touch = _sim.Touch  # one touch: index (in the touch log), time_down/up, x/y_down/up (px), peak_force, gesture, ...
TouchscreenConfig = _sim.TouchscreenConfig
ScreenFrame = _sim.ScreenFrame

SCENE = Path(__file__).resolve().parents[2] / "urdf" / "scene.xml"
ARM_JOINTS = ("right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2")
GESTURES = game.ACTIONS  # a touch's gesture g >= 0 is the direction GESTURES[g]
HAND_CAMERA = "right_hand_camera"
OVERVIEW_CAMERA = "overview"
# Baxter's cuff camera in its 640 x 400 mode (16:10; fovy 52.7 deg in the scene, see make_scene.py).
HAND_CAMERA_SIZE = (640, 400)
# Viewing pose: the hand camera 17 cm above the screen's centre looking straight down, the screen
# upright in the image (its top at the image's top), the whole screen in view; found by IK on the
# scene (tests/python/test_sim.py::test_viewing_pose_sees_the_whole_screen checks it).
VIEWING_Q = np.asarray(_sim.viewing_qpos())  # cpp/sim/world.h viewing_qpos(), the one definition
TIMESTEP = 0.002


def scene_path(scene=None) -> Path:
    """The scene file: `scene`, else $BAXTER2048_SCENE, else the project's urdf/scene.xml."""
    p = Path(scene) if scene is not None else Path(os.environ.get("BAXTER2048_SCENE", SCENE))
    if not p.exists():
        raise FileNotFoundError(f"MuJoCo scene {p} not found (generate it: python scripts/make_scene.py)")
    return p


class World:
    """baxter2048's MuJoCo world (numpy in, numpy out); wraps the C++ World of cpp/sim."""

    def __init__(self, scene=None, game=None, layout: display.Layout = display.LAYOUT):
        self.scene = scene_path(scene)
        self._w = _sim.World(str(self.scene))
        self.layout = layout
        if tuple(self._w.screen_size) != layout.size_px:
            raise ValueError(f"display layout is {layout.size_px} px but the scene's screen texture is "
                             f"{tuple(self._w.screen_size)} px")
        self.configure_touchscreen(board=layout.board_px, pixels_per_css_pixel=layout.pixel_ratio)
        self.game = None
        self.moves: list[tuple[int, int, bool, int]] = []  # (touch index, action, moved, gain)
        self._applied = 0  # touches [0, _applied) have been offered to the game
        self.attach_game(game)

    @property
    def core(self):
        """The C++ World (baxter2048._core.sim.World) for bindings that work on the same model."""
        return self._w

    # ---------------------------------------------------------------- the game on the phone
    def attach_game(self, game) -> None:
        """Show `game` (a baxter2048.game.Game, or None for a blank game screen) on the phone."""
        self.game = game
        self._applied = self._w.touch_count
        self.show_game()

    def show_game(self) -> None:
        """Redraws the screen texture from the game (an empty board if there is none)."""
        if self.game is None:
            self.set_screen(display.draw(np.zeros((4, 4), np.int64), 0, layout=self.layout))
        else:
            self.set_screen(display.draw_game(self.game, layout=self.layout))

    def set_screen(self, rgb) -> None:
        """Replace the screen image (H x W x 3 uint8 at the screen's pixel size)."""
        self._w.set_screen_texture(np.ascontiguousarray(rgb, dtype=np.uint8))

    def apply_gesture(self, touch: Touch) -> tuple[bool, int] | None:
        """Offers the next registered touch to the game: its gesture (if any) steps the game and the
        screen is redrawn when the game changed. Returns (moved, gain), or None for a touch without a
        gesture. Only touches from this world's touchscreen log, in order, are accepted."""
        log = self._w.touches(touch.index)[:1] if 0 <= touch.index < self._w.touch_count else []
        if not log or log[0] != touch:
            raise ValueError(f"touch {touch.index} is not a touch registered by this world's touchscreen")
        if touch.index != self._applied:
            raise ValueError(f"touch {touch.index} is out of order: the next touch to apply is {self._applied}")
        self._applied += 1
        if touch.gesture < 0 or self.game is None:
            return None
        if self.game.over:
            return (False, 0)
        moved, gain = self.game.step(touch.gesture)
        self.moves.append((touch.index, touch.gesture, bool(moved), int(gain)))
        if moved:
            self.show_game()
        return bool(moved), int(gain)

    def apply_touches(self) -> list[Touch]:
        """Hands every touch the touchscreen registered since the last call (or since the game was
        attached) to the game, in order (apply_gesture); returns them. Whatever steps the C++ world
        (`core`) directly calls this afterwards, as `step` does."""
        new = self.touches(self._applied)
        for t in new:
            self.apply_gesture(t)
        return new

    # ---------------------------------------------------------------- physics
    def step(self, n: int = 1, ctrl=None) -> list[Touch]:
        """Advances n timesteps (2 ms each), holding `ctrl` (7 joint targets) if given, then applies
        the gestures of touches completed meanwhile. Returns those touches."""
        if ctrl is not None:
            self._w.set_ctrl(np.asarray(ctrl, dtype=np.float64))
        self._w.step(int(n))
        return self.apply_touches()

    def follow(self, ctrl_trajectory, substeps: int = 6) -> list[Touch]:
        """Plays a T x 7 array of joint targets, each held for `substeps` steps (12 ms knots by default)."""
        traj = np.asarray(ctrl_trajectory, dtype=np.float64)
        if traj.ndim != 2 or traj.shape[1] != self.nu:
            raise ValueError(f"ctrl_trajectory must be T x {self.nu}, got shape {traj.shape}")
        touches = []
        for u in traj:
            touches += self.step(substeps, ctrl=u)
        return touches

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

    @property
    def qpos(self) -> np.ndarray:
        return self._w.get_state()[1]

    @property
    def qvel(self) -> np.ndarray:
        return self._w.get_state()[2]

    @property
    def ctrl(self) -> np.ndarray:
        return self._w.get_state()[3]

    @property
    def ctrl_range(self) -> np.ndarray:
        """nu x 2: the joint limits, which are also the servo targets' range."""
        return self._w.ctrl_range

    @property
    def servo_gains(self) -> np.ndarray:
        """nu x 2: (kp, kv) of each joint's position servo, torque = kp (ctrl - q) - kv qdot."""
        return self._w.servo_gains

    @property
    def joint_names(self) -> list[str]:
        return list(self._w.actuator_names)

    def get_state(self) -> dict:
        t, q, v, u = self._w.get_state()
        return {"time": t, "qpos": q, "qvel": v, "ctrl": u}

    def set_state(self, state: dict) -> None:
        self._w.set_state(float(state["time"]), np.asarray(state["qpos"], np.float64),
                          np.asarray(state["qvel"], np.float64), np.asarray(state["ctrl"], np.float64))

    def set_qpos(self, q) -> None:
        """Puts the arm at q at rest, with the servos holding it there."""
        self._w.set_qpos(np.asarray(q, dtype=np.float64))

    def reset(self) -> None:
        """Back to t = 0 and q = 0; clears the touch log (the game is kept)."""
        self._w.reset()
        self._applied = 0

    # ---------------------------------------------------------------- poses, cameras, rendering
    def body_pose(self, body: str) -> np.ndarray:
        return self._w.body_pose(body)

    def geom_pose(self, geom: str) -> np.ndarray:
        return self._w.geom_pose(geom)

    def camera_pose(self, camera: str = HAND_CAMERA) -> np.ndarray:
        """4x4 pose of a MuJoCo camera frame (it looks along its -z, image up = its +y)."""
        return self._w.camera_pose(camera)

    def camera_intrinsics(self, camera: str = HAND_CAMERA, width: int = HAND_CAMERA_SIZE[0],
                          height: int = HAND_CAMERA_SIZE[1]) -> np.ndarray:
        return self._w.camera_intrinsics(camera, int(width), int(height))

    @property
    def camera_names(self) -> list[str]:
        return list(self._w.camera_names)

    def render(self, camera: str = OVERVIEW_CAMERA, width: int = 640, height: int = 480) -> np.ndarray:
        """H x W x 3 uint8 RGB image from a camera (row 0 at the top)."""
        return self._w.render(camera, int(width), int(height))

    def hand_image(self, width: int = HAND_CAMERA_SIZE[0], height: int = HAND_CAMERA_SIZE[1]) -> np.ndarray:
        return self.render(HAND_CAMERA, width, height)

    @property
    def render_backend(self) -> str:
        return self._w.render_backend

    # ---------------------------------------------------------------- the touchscreen
    @property
    def screen_size(self) -> tuple[int, int]:
        return tuple(self._w.screen_size)

    @property
    def touching(self) -> bool:
        return self._w.touching

    def touches(self, start: int = 0) -> list[Touch]:
        return self._w.touches(int(start))

    def touch_samples(self) -> np.ndarray:
        """N x 4: time (s), x, y (screen px), normal force (N) of every physics step in contact."""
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
        """The screen's true pose, size and pixel grid now (pixels <-> world both ways)."""
        return self._w.screen_frame

    def world_to_pixel(self, point) -> tuple[float, float]:
        """A world point projected onto the screen, in screen pixels (not clipped)."""
        x, y = self.screen_frame.world_to_pixel(np.asarray(point, dtype=np.float64))
        return float(x), float(y)

    def pixel_to_world(self, x: float, y: float) -> np.ndarray:
        """The point on the glass's surface under screen pixel (x, y)."""
        return self.screen_frame.pixel_to_world(np.array([x, y], dtype=np.float64))


# -------------------------------------------------------------------- README pictures
def save_screenshots(folder, seed: int = 0, moves: int = 60) -> list[Path]:
    """display.png (the phone's screen, half size), hand_camera.png (the viewing pose's hand-camera
    image) and overview.png (the third-person camera, the stylus on the screen) of a game after
    `moves` seeded random moves."""
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    g = game.Game(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(moves):
        if g.over:
            break
        g.step(int(rng.choice(g.legal_actions())))
    world = World(game=g)
    screen = display.draw_game(g)
    out = [folder / "display.png", folder / "hand_camera.png", folder / "overview.png"]
    Image.fromarray(screen).resize((screen.shape[1] // 2, screen.shape[0] // 2), Image.LANCZOS).save(out[0])
    world.set_qpos(VIEWING_Q)
    Image.fromarray(world.hand_image(*HAND_CAMERA_SIZE)).save(out[1])
    ik = _core.control.ArmIk(world.core, "stylus_tip")
    x0, y0, x1, y1 = world.layout.board_px
    above = world.pixel_to_world((x0 + x1) / 2, (y0 + y1) / 2) + 0.004 * world.screen_frame.normal
    world.set_qpos(ik.solve(above, -world.screen_frame.normal, VIEWING_Q).q)
    Image.fromarray(world.render(OVERVIEW_CAMERA, 640, 480)).save(out[2])
    return out


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description="Write the README pictures of the world.")
    ap.add_argument("--screenshots", default="docs/images", help="folder for display/hand_camera/overview.png")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    for p in save_screenshots(a.screenshots, seed=a.seed):
        print(p)
