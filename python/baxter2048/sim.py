"""The MuJoCo world: Baxter's right arm with a stylus, a phone on a table, its touchscreen and cameras.

    from baxter2048 import sim, game
    world = sim.World(game=game.Game(seed=0))
    world.set_qpos(sim.VIEWING_Q)            # the hand camera sees the whole screen
    image = world.hand_image()               # H x W x 3 uint8 RGB
    world.step(250, ctrl=q_target)           # physics; swipes on the screen move the game

The game is stepped only by gestures the touchscreen registered from real contacts (`step` applies
each new one through `apply_gesture`), and the screen texture is redrawn whenever the game changes.
MuJoCo warnings (instability, bad numbers, full contact buffers) raise `MujocoError` with MuJoCo's text.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baxter2048 import _core, display

_sim = _core.sim
MujocoError = _sim.MujocoError
gesture_of = _sim.gesture_of

SCENE = Path(__file__).resolve().parents[2] / "urdf" / "scene.xml"
ARM_JOINTS = ("right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2")
GESTURES = ("up", "right", "down", "left")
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


@dataclass(frozen=True)
class Touch:
    """One touch of the stylus on the screen, from touch-down to touch-up (screen pixels, seconds, N)."""

    index: int
    time_down: float
    time_up: float
    x_down: float
    y_down: float
    x_up: float
    y_up: float
    peak_force: float
    samples: int
    started_on_board: bool
    ended_at_edge: bool
    unsafe: bool
    gesture: int  # 0 up, 1 right, 2 down, 3 left, -1 none

    @property
    def direction(self) -> str | None:
        return GESTURES[self.gesture] if self.gesture >= 0 else None


class World:
    """baxter2048's MuJoCo world (numpy in, numpy out); wraps the C++ World of cpp/sim."""

    def __init__(self, scene=None, game=None, layout: display.Layout = display.LAYOUT):
        self.scene = scene_path(scene)
        self._w = _sim.World(str(self.scene))
        self.layout = layout
        if tuple(self._w.screen_size) != layout.size_px:
            raise ValueError(f"display layout is {layout.size_px} px but the scene's screen texture is "
                             f"{tuple(self._w.screen_size)} px")
        self._w.configure_touchscreen({"board": layout.board_px, "pixels_per_css_pixel": layout.pixel_ratio})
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
        if not log or Touch(index=touch.index, **log[0]) != touch:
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

    # ---------------------------------------------------------------- physics
    def step(self, n: int = 1, ctrl=None) -> list[Touch]:
        """Advances n timesteps (2 ms each), holding `ctrl` (7 joint targets) if given, then applies
        the gestures of touches completed meanwhile. Returns those touches."""
        if ctrl is not None:
            self._w.set_ctrl(np.asarray(ctrl, dtype=np.float64))
        self._w.step(int(n))
        new = self.touches(self._applied)
        for t in new:
            self.apply_gesture(t)
        return new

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
        return [Touch(index=start + k, **t) for k, t in enumerate(self._w.touches(int(start)))]

    def touch_samples(self) -> np.ndarray:
        """N x 4: time (s), x, y (screen px), normal force (N) of every physics step in contact."""
        return self._w.touch_samples()

    def touch_config(self) -> dict:
        return self._w.touch_config()

    def configure_touchscreen(self, **settings) -> None:
        """down_force, up_force, unsafe_force (N), pixels_per_css_pixel, swipe_threshold_css, board."""
        self._w.configure_touchscreen(settings)

    def clear_touch_log(self) -> None:
        self._w.clear_touch_log()
        self._applied = 0

    def world_to_pixel(self, point) -> tuple[float, float]:
        return self._w.world_to_pixel(np.asarray(point, dtype=np.float64))

    def pixel_to_world(self, x: float, y: float) -> np.ndarray:
        """The point on the glass's surface under screen pixel (x, y)."""
        hx, hy, hz = self._w.screen_half_size
        w, h = self.screen_size
        local = np.array([x / w * 2 * hx - hx, hy - y / h * 2 * hy, hz, 1.0])
        return (self.geom_pose("screen") @ local)[:3]


# -------------------------------------------------------------------- scripted joint-space swipes
class StylusIK:
    """Inverse kinematics of the stylus tip pointing straight down (5 constraints, 7 joints), on a
    private copy of the scene so the world being simulated is untouched. Damped least squares on
    MuJoCo's own forward kinematics, with a pull towards q0 in the null space so that neighbouring
    points give neighbouring joint vectors (joint-space interpolation between them stays straight)."""

    def __init__(self, scene=None):
        self._w = _sim.World(str(scene_path(scene)))
        rng = self._w.ctrl_range
        self.lower, self.upper = rng[:, 0] + 1e-3, rng[:, 1] - 1e-3

    def tip_pose(self, q) -> np.ndarray:
        self._w.set_qpos(np.asarray(q, dtype=np.float64))
        return self._w.body_pose("stylus_tip")

    def _error(self, q, point):
        T = self.tip_pose(q)
        return np.concatenate([point - T[:3, 3], np.cross(T[:3, 2], [0.0, 0.0, -1.0])])

    def solve(self, point, q0, tol: float = 1e-7, accept: float = 1e-5, iterations: int = 100) -> np.ndarray:
        """Joints putting the tip at `point` (world frame) pointing down, near q0; RuntimeError if the
        residual (m, plus rad of tilt) stays above `accept`."""
        point = np.asarray(point, dtype=np.float64)
        q = np.clip(np.asarray(q0, dtype=np.float64), self.lower, self.upper)
        q_rest = q.copy()
        for _ in range(iterations):
            e = self._error(q, point)
            if np.linalg.norm(e) < tol:
                return q
            J = np.empty((6, 7))
            for j in range(7):
                dq = np.zeros(7)
                dq[j] = 1e-6
                J[:, j] = (e - self._error(q + dq, point)) / 1e-6
            JJt = J @ J.T + 1e-6 * np.eye(6)
            step = J.T @ np.linalg.solve(JJt, e)
            null = np.eye(7) - J.T @ np.linalg.solve(JJt, J)
            q = np.clip(q + step + 0.1 * null @ (q_rest - q), self.lower, self.upper)
        e = self._error(q, point)
        if np.linalg.norm(e) < accept:
            return q
        raise RuntimeError(f"StylusIK: no solution for tip at {point} (residual {np.linalg.norm(e):.2e})")


# A joint vector with the stylus tip near the screen's centre, pointing down: the IK seed for swipes.
PRESS_SEED_Q = np.array([0.544, -0.284, 0.049, 1.158, -0.073, 0.699, 0.0])


def _smoothstep(s):
    return s * s * (3 - 2 * s)


def scripted_swipe(world: World, start_px, end_px, depth: float = 0.0012, hover: float = 0.01,
                   speed: float = 0.05, approach_speed: float = 0.01, dwell: float = 0.2, knot: float = 0.012,
                   ik: StylusIK | None = None, q_start=None) -> np.ndarray:
    """Joint targets (T x 7, one every `knot` s) for a press-and-drag scripted in joint space: from
    `q_start` (default: the world's current ctrl) to `hover` m above the start pixel, down at
    `approach_speed` to `depth` m below the glass (the servo presses the soft tip in: 1.2 mm gives
    ~1 N), a drag to the end pixel at `speed` m/s, and a lift. Every knot is an IK solution on the
    Cartesian path; each target leads by kv/kp times the joint velocity, which cancels the PD
    servo's velocity lag (torque = kp (ctrl - q) - kv qdot = kp (q_d - q) + kv (qdot_d - qdot))."""
    ik = ik or StylusIK(world.scene)
    q0 = np.asarray(world.ctrl if q_start is None else q_start, dtype=np.float64)
    up = world.geom_pose("screen")[:3, 2]
    a, b = world.pixel_to_world(*start_px), world.pixel_to_world(*end_px)
    a_hover, b_hover = a + hover * up, b + hover * up
    a_near = a + 0.002 * up
    q_hover = ik.solve(a_hover, PRESS_SEED_Q)
    # Cartesian segments after the joint-space move to the hover point: (from, to, duration, smooth).
    segments = [
        (a_hover, a_near, 0.3, True),
        (a_near, a - depth * up, (0.002 + depth) / approach_speed, False),
        (a - depth * up, a - depth * up, dwell, False),
        (a - depth * up, b - depth * up, max(knot, np.linalg.norm(b - a) / speed), True),
        (b - depth * up, b - depth * up, 0.1, False),
        (b - depth * up, b_hover, 0.3, True),
        (b_hover, b_hover, 0.2, False),
    ]
    move_time = max(0.5, float(np.max(np.abs(q_hover - q0))) / 0.6)  # <= 0.6 rad/s on any joint
    total = move_time + sum(seg[2] for seg in segments)
    times = np.arange(0.0, total + knot, knot) + knot / 2  # each target is held around its knot's middle
    qs = []
    q = q_hover
    for t in times:
        if t < move_time:
            qs.append(q0 + (q_hover - q0) * _smoothstep(t / move_time))
            continue
        t -= move_time
        for p0, p1, dur, smooth in segments:
            if t <= dur or (p0, p1, dur, smooth) is segments[-1]:
                s_ = min(1.0, t / dur)
                p = p0 + (p1 - p0) * (_smoothstep(s_) if smooth else s_)
                break
            t -= dur
        q = ik.solve(p, q)
        qs.append(q)
    qs = np.array(qs)
    kp, kv = world.servo_gains.T
    qdot = np.gradient(qs, knot, axis=0)
    lo, hi = world.ctrl_range.T
    return np.clip(qs + (kv / kp) * qdot, lo, hi)


# -------------------------------------------------------------------- README pictures
def save_screenshots(folder, seed: int = 0, moves: int = 60) -> list[Path]:
    """display.png (the phone's screen, half size), hand_camera.png (the viewing pose's hand-camera
    image) and overview.png (the third-person camera, the stylus on the screen) of a game after
    `moves` seeded random moves."""
    from PIL import Image

    from baxter2048 import game as game_mod

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    g = game_mod.Game(seed=seed)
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
    ik = StylusIK(world.scene)
    x0, y0, x1, y1 = world.layout.board_px
    world.set_qpos(ik.solve(world.pixel_to_world((x0 + x1) / 2, (y0 + y1) / 2) + [0, 0, 0.004], PRESS_SEED_Q))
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
