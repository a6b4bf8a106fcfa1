"""The MuJoCo world: scene vs URDF, servos, the soft tip, the touchscreen's gestures, the game hookup,
the hand camera, MuJoCo's warnings as exceptions, several worlds per process and per pool."""

from __future__ import annotations

import multiprocessing as mp
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from baxter2048 import control, display, game, sim

ROOT = Path(__file__).resolve().parents[2]
FRAMES = ("right_hand", "right_hand_camera", "right_gripper", "stylus_tip", "right_wrist", "right_upper_shoulder")


@pytest.fixture(scope="module")
def ik():
    """The stylus tip's IK (the C++ ArmIk), converged tightly (the tests below place the tip to 0.1 mm), with
    a pull toward the seed too weak to bias the solution at that tolerance."""
    settings = control.ArmIkSettings()
    settings.position_tolerance, settings.axis_tolerance, settings.posture_weight = 1e-7, 1e-6, 1e-5
    return control.stylus_ik(sim.World(), settings)


def solve(ik, point, seed=None):
    """Joints putting the stylus tip at `point` pointing straight down, near `seed` (None: the middle of
    the joint ranges, which puts the elbow up and the wrist above the phone)."""
    r = ik.solve(np.asarray(point, dtype=np.float64), [0.0, 0.0, -1.0], seed)
    assert r.converged, (point, r)
    return r.q


@pytest.fixture()
def world():
    return sim.World()


def board_center():
    x0, y0, x1, y1 = display.LAYOUT.board_px
    return (x0 + x1) / 2, (y0 + y1) / 2


def _smoothstep(s):
    return s * s * (3 - 2 * s)


def scripted_swipe(world, ik, start_px, end_px, depth: float = 0.0012, hover: float = 0.01, speed: float = 0.05,
                   approach_speed: float = 0.01, dwell: float = 0.2, knot: float = 0.012) -> np.ndarray:
    """Joint targets (T x 7, one every `knot` s) for a press-and-drag scripted in joint space: from the
    world's current ctrl to `hover` m above the start pixel, down at `approach_speed` to `depth` m below
    the glass (the servo presses the soft tip in: 1.2 mm gives ~1 N), a drag to the end pixel at `speed`
    m/s, and a lift. Every knot is an IK solution on the Cartesian path; each target leads by kv/kp times
    the joint velocity, which cancels the PD servo's velocity lag."""
    q0 = np.asarray(world.ctrl, dtype=np.float64)
    up = world.screen_frame.normal
    a, b = world.pixel_to_world(*start_px), world.pixel_to_world(*end_px)
    a_hover, b_hover = a + hover * up, b + hover * up
    a_near = a + 0.002 * up
    q_hover = solve(ik, a_hover, q0)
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
        q = solve(ik, p, q)
        qs.append(q)
    qs = np.array(qs)
    kp, kv = world.servo_gains.T
    qdot = np.gradient(qs, knot, axis=0)
    lo, hi = world.ctrl_range.T
    return np.clip(qs + (kv / kp) * qdot, lo, hi)


def swipe(world, ik, start, end, **kw):
    world.set_qpos(solve(ik, world.pixel_to_world(*start) + [0, 0, 0.025]))  # 2.5 cm above the start
    return world.follow(scripted_swipe(world, ik, start, end, **kw))


# ------------------------------------------------------------------------ the scene
def test_scene_is_generated_from_the_urdf(tmp_path):
    out = tmp_path / "scene.xml"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_scene.py"), "--out", str(out)], check=True,
                   capture_output=True)
    assert out.read_text() == (ROOT / "urdf" / "scene.xml").read_text(), \
        "urdf/scene.xml is stale: run python scripts/make_scene.py"


def test_mujoco_frames_match_kdl_fk(world):
    kinematics = pytest.importorskip("baxter2048.kinematics")
    arm = kinematics.Arm(tip="stylus_tip")
    lo, hi = world.ctrl_range.T
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(200):
        q = rng.uniform(lo, hi)
        world.set_qpos(q)
        for f in FRAMES:
            T_mj, T_kdl = world.body_pose(f), arm.fk_frame(q, f)
            worst = max(worst, np.abs(T_mj[:3, 3] - T_kdl[:3, 3]).max(), np.abs(T_mj[:3, :3] - T_kdl[:3, :3]).max())
    assert worst <= 1e-6


def test_hand_camera_sits_at_the_urdf_camera_frame(world):
    kinematics = pytest.importorskip("baxter2048.kinematics")
    arm = kinematics.Arm(tip="right_hand_camera")
    q = sim.VIEWING_Q
    world.set_qpos(q)
    T_frame, T_cam = arm.fk(q), world.camera_pose("right_hand_camera")
    flip = np.diag([1.0, -1.0, -1.0])  # MuJoCo cameras look along -z with y up; the URDF frame along +z, y down
    assert np.allclose(T_cam[:3, 3], T_frame[:3, 3], atol=1e-9)
    assert np.allclose(T_cam[:3, :3], T_frame[:3, :3] @ flip, atol=1e-9)


def test_actuators_are_the_arm_joints_with_their_limits(world):
    urdf = (ROOT / "urdf" / "baxter_right_arm.urdf").read_text()
    assert world.joint_names == list(sim.ARM_JOINTS)
    for name, (lo, hi) in zip(sim.ARM_JOINTS, world.ctrl_range):
        joint = re.search(rf'<joint name="{name}".*?</joint>', urdf, re.S).group(0)
        limit = re.search(r'lower="([^"]+)" upper="([^"]+)"', joint)
        assert (lo, hi) == pytest.approx((float(limit.group(1)), float(limit.group(2))))


def test_servos_hold_still_and_track_a_step(world):
    world.set_qpos(sim.VIEWING_Q)
    world.step(500)  # 1 s: gravity compensation leaves nothing for the servos to fight
    assert np.abs(world.qpos - sim.VIEWING_Q).max() < 1e-6
    target = sim.VIEWING_Q + 0.05
    errors = []
    for _ in range(200):
        world.step(1, ctrl=target)
        errors.append(np.abs(world.qpos - target).max())
    assert errors[149] < 2e-3  # within 2 mrad 0.3 s after a 50 mrad step on every joint
    overshoot = (world.qpos - target)  # settled from below: no ringing beyond 10 %
    assert np.abs(overshoot).max() < 5e-3


def test_tip_is_soft(world, ik):
    # Pressing the servo target 1.2 mm below the glass: the soft tip takes ~1 N at ~1 mm.
    top = world.pixel_to_world(*board_center())
    q = solve(ik, top + [0, 0, 0.002])
    world.set_qpos(q)
    for k in range(1, 161):  # 10 mm/s down to 1.2 mm below the surface
        q = solve(ik, top + [0, 0, 0.002 - 0.0032 * k / 160], q)
        world.step(2, ctrl=q)
    world.step(750)
    force = world.touch_samples()[-1, 3]
    indent = top[2] - world.body_pose("stylus_tip")[2, 3]
    assert 0.7 < force < 1.3
    assert 0.0007 < indent < 0.0013
    assert 0.7e3 < force / indent < 1.3e3  # N/m
    assert world.touches() == [] and world.touching  # one touch, still down


def test_the_whole_screen_is_reachable_stylus_down(world, ik):
    """The phone lies in the arm's dexterous workspace: the tip reaches every corner of the glass
    and every cell, pointing straight down, with every joint at least 0.3 rad inside its limits."""
    w, h = world.screen_size
    points = [(0, 0), (w, 0), (w, h), (0, h)] + [display.LAYOUT.cell_center_px(r, c) for r in range(4)
                                                  for c in range(4)]
    lo, hi = world.ctrl_range.T
    for x, y in points:
        q = solve(ik, world.pixel_to_world(x, y))
        assert np.minimum(q - lo, hi - q).min() > 0.3, (x, y, q)
        T = ik.pose(q)
        assert np.allclose(T[:3, 3], world.pixel_to_world(x, y), atol=1e-5)
        assert T[2, 2] < -0.99999


def test_the_screen_frame_maps_pixels_to_the_glass_and_back(world):
    frame = world.screen_frame
    W, H = world.screen_size
    assert (frame.width_px, frame.height_px) == (W, H)
    hx, hy, hz = world.core.screen_half_size
    T = world.geom_pose("screen")
    corners = np.array([[0, 0], [W, 0], [W, H], [0, H]], dtype=float)
    # The glass box's outer face, read from its pose: (x, y) pixels at local (+-hx, -+hy, +hz).
    local = np.c_[corners[:, 0] / W * 2 * hx - hx, hy - corners[:, 1] / H * 2 * hy, np.full(4, hz), np.ones(4)]
    assert np.allclose(frame.pixel_to_world(corners), (local @ T.T)[:, :3], atol=1e-12)
    points = frame.pixel_to_world(corners, height_above=0.01)
    assert np.allclose((points - frame.center) @ frame.normal, 0.01)
    assert np.allclose(frame.world_to_pixel(points), corners, atol=1e-9)
    assert np.allclose(world.world_to_pixel(world.pixel_to_world(100.5, 700.25)), (100.5, 700.25), atol=1e-9)


# ------------------------------------------------------------------------ the touchscreen
@pytest.mark.parametrize("direction, delta", [("up", (0, -150)), ("right", (150, 0)), ("down", (0, 150)),
                                              ("left", (-150, 0))])
def test_press_and_drag_registers_each_direction(world, ik, direction, delta):
    c = board_center()
    touches = swipe(world, ik, c, (c[0] + delta[0], c[1] + delta[1]))
    assert [t.direction for t in touches] == [direction]
    t = touches[0]
    assert t.started_on_board and not t.unsafe and not t.ended_at_edge
    assert t.peak_force < 5.0
    moved = np.array([t.x_up - t.x_down, t.y_up - t.y_down])
    assert np.linalg.norm(moved - delta) < 30  # px (0.1 mm each): the stylus lands where it was sent


def test_a_tap_registers_nothing(world, ik):
    c = board_center()
    touches = swipe(world, ik, c, c)
    assert len(touches) == 1
    assert touches[0].gesture == -1 and touches[0].direction is None
    assert np.hypot(touches[0].x_up - touches[0].x_down, touches[0].y_up - touches[0].y_down) < 10  # < 5 CSS px


def test_hovering_2mm_above_registers_nothing(world, ik):
    c = board_center()
    touches = swipe(world, ik, c, (c[0] + 150, c[1]), depth=-0.002)
    assert touches == []
    assert len(world.touch_samples()) == 0


def test_a_drag_off_the_screen_is_clipped_at_its_edge(world, ik):
    c = board_center()
    w, _ = world.screen_size
    touches = swipe(world, ik, c, (w + 250, c[1]))  # 25 mm past the right edge of the glass
    assert [t.direction for t in touches] == ["right"]
    t = touches[0]
    assert t.ended_at_edge and t.x_up <= w
    assert t.x_up > w - 80  # the touch lasted until the tip left the glass
    samples = world.touch_samples()
    assert samples[:, 1].max() <= w and samples[:, 1].min() >= 0


def test_a_touch_must_start_on_the_board(world, ik):
    x0, y0, x1, y1 = display.LAYOUT.board_px
    start = ((x0 + x1) / 2, y0 - 100)  # above the board, on the score area
    touches = swipe(world, ik, start, (start[0] + 150, start[1]))
    assert len(touches) == 1 and not touches[0].started_on_board and touches[0].gesture == -1


def test_the_original_gesture_rule():
    g = sim.gesture_of
    assert [g(0, -11), g(11, 0), g(0, 11), g(-11, 0)] == [0, 1, 2, 3]
    assert g(10, 0) == -1 and g(-10, 0) == -1 and g(3, 4) == -1  # the magnitude must exceed 10 CSS px
    assert g(20, 20) == 2 and g(-20, -20) == 0  # ties go to the vertical axis (absDx > absDy is false)
    assert g(21, -20) == 1


def test_unsafe_force_is_flagged(world, ik):
    c = board_center()
    touches = swipe(world, ik, c, (c[0] + 150, c[1]), depth=0.004)  # servo 4 mm into the glass
    assert len(touches) == 1 and touches[0].peak_force > 5.0 and touches[0].unsafe


def test_touchscreen_settings_are_checked(world):
    with pytest.raises(ValueError, match="up_force"):
        world.configure_touchscreen(down_force=0.1, up_force=0.2)
    with pytest.raises(ValueError, match="unknown touchscreen setting"):
        world.configure_touchscreen(force=1)
    world.configure_touchscreen(down_force=0.2, up_force=0.1)
    assert world.touch_config().down_force == 0.2 and world.touch_config().up_force == 0.1
    assert world.touch_config().board == display.LAYOUT.board_px


# ------------------------------------------------------------------------ the game on the phone
def test_swipes_step_the_game_and_redraw_the_screen(ik):
    g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 0, 0, 0], [0, 4, 0, 0], [0, 0, 0, 0]]), seed=1)
    world = sim.World(game=g)
    before = world.render("phone_top", 160, 120)
    c = board_center()
    touches = swipe(world, ik, c, (c[0] - 150, c[1]))  # left: 2 + 2 merge
    assert [t.direction for t in touches] == ["left"]
    assert world.moves == [(0, 3, True, 4)] and g.board[0, 0] == 4 and g.score == 4
    after = world.render("phone_top", 160, 120)
    assert np.abs(after.astype(int) - before).max() > 50


def test_touches_made_by_stepping_the_core_world_reach_the_game_through_apply_touches(ik):
    g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]), seed=1)
    world = sim.World(game=g)
    c = board_center()
    world.set_qpos(solve(ik, world.pixel_to_world(*c) + [0, 0, 0.025]))
    for q in scripted_swipe(world, ik, c, (c[0] - 150, c[1])):
        world.core.set_ctrl(q)
        world.core.step(6)
    assert g.moves == 0, "the core world's steps alone do not move the game"
    touches = world.apply_touches()
    assert [t.direction for t in touches] == ["left"] and [t.index for t in touches] == [0]
    assert g.moves == 1 and g.board[0, 0] == 4
    assert world.apply_touches() == [], "each touch reaches the game once"


def test_the_game_moves_only_on_registered_touches(ik):
    g = game.Game(seed=3)
    world = sim.World(game=g)
    c = board_center()
    swipe(world, ik, c, c)  # a tap: a touch without a gesture
    assert g.moves == 0 and world.moves == []
    fake = world.touches()[0]  # the tap, dressed up as a swipe right
    fake.x_up, fake.gesture = c[0] + 100, 1
    with pytest.raises(ValueError, match="not a touch registered"):
        world.apply_gesture(fake)
    assert g.moves == 0


# ------------------------------------------------------------------------ the hand camera
def screen_to_image_homography(world, width, height):
    """Maps screen pixels (x, y, 1) to hand-camera image pixels, from the known poses."""
    K = world.camera_intrinsics("right_hand_camera", width, height)
    T_cam = world.camera_pose("right_hand_camera")
    # MuJoCo camera -> optical frame (z forward, y down); world -> optical.
    R_opt = T_cam[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    W, H = world.screen_size
    corners_px = np.array([[0, 0], [W, 0], [W, H], [0, H]], dtype=float)
    pts = []
    for x, y in corners_px:
        p = R_opt.T @ (world.pixel_to_world(x, y) - T_cam[:3, 3])
        uv = K @ p
        pts.append(uv[:2] / uv[2])
    return homography(corners_px, np.array(pts))


def homography(src, dst):
    A = []
    for (x, y), (u, v) in zip(src, dst):
        A += [[x, y, 1, 0, 0, 0, -u * x, -u * y, -u], [0, 0, 0, x, y, 1, -v * x, -v * y, -v]]
    return np.linalg.svd(np.array(A))[2][-1].reshape(3, 3)


def warp_to_screen(image, Hs, size, step=2):
    """Samples the camera image at every `step`-th screen pixel (bilinear)."""
    W, H = size
    ys, xs = np.mgrid[0:H:step, 0:W:step] + 0.5 * step
    p = Hs @ np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    u, v = p[0] / p[2] - 0.5, p[1] / p[2] - 0.5  # pixel centres at +0.5
    u0, v0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fu, fv = (u - u0)[:, None], (v - v0)[:, None]
    h, w = image.shape[:2]
    u0, v0 = np.clip(u0, 0, w - 2), np.clip(v0, 0, h - 2)
    im = image.astype(float)
    out = (im[v0, u0] * (1 - fu) * (1 - fv) + im[v0, u0 + 1] * fu * (1 - fv) + im[v0 + 1, u0] * (1 - fu) * fv
           + im[v0 + 1, u0 + 1] * fu * fv)
    return out.reshape(xs.shape + (3,))


def test_viewing_pose_sees_the_whole_screen(world):
    world.set_qpos(sim.VIEWING_Q)
    w, h = sim.HAND_CAMERA_SIZE
    Hs = screen_to_image_homography(world, w, h)
    W, H = world.screen_size
    for x, y in [(0, 0), (W, 0), (W, H), (0, H)]:
        p = Hs @ [x, y, 1]
        u, v = p[:2] / p[2]
        assert 0 <= u < w and 0 <= v < h


def test_hand_camera_sees_the_display(world):
    """The hand-camera image (640 x 400), warped back to screen pixels by the known camera pose and
    intrinsics, matches the display image on the board: mean absolute difference <= 8 levels (measured
    5.7: each camera pixel covers ~4.3 screen pixels, so tile and glyph edges blur) and every cell's
    median colour within 4 levels of the display's (measured 0.85: the screen's emission and the
    lights reproduce the texture's colours)."""
    board = np.array([[2, 4, 8, 16], [32, 64, 128, 256], [512, 1024, 2048, 4096], [0, 2, 0, 8]])
    shown = display.draw(board, score=1234)
    world.set_screen(shown)
    world.set_qpos(sim.VIEWING_Q)
    w, h = sim.HAND_CAMERA_SIZE
    image = world.hand_image()
    assert image.shape == (h, w, 3) and image.dtype == np.uint8
    step = 2
    back = warp_to_screen(image, screen_to_image_homography(world, w, h), world.screen_size, step)
    x0, y0, x1, y1 = (int(v) // step for v in display.LAYOUT.board_px)
    diff = np.abs(back[y0:y1, x0:x1] - shown[::step, ::step][y0:y1, x0:x1])
    assert diff.mean() <= 8.0, f"mean abs difference {diff.mean():.2f}"
    for r in range(4):
        for c in range(4):
            cx0, cy0, cx1, cy1 = (int(v) // step for v in display.LAYOUT.cell_px(r, c))
            seen = np.median(back[cy0:cy1, cx0:cx1].reshape(-1, 3), axis=0)
            truth = np.median(shown[::step, ::step][cy0:cy1, cx0:cx1].reshape(-1, 3), axis=0)
            assert np.abs(seen - truth).max() <= 4, (r, c, seen, truth)


# ------------------------------------------------------------------------ MuJoCo's errors and warnings
def test_a_nan_state_raises_with_mujocos_text(world):
    t, q, v, u = world.get_state().values()
    q = q.copy()
    q[2] = np.nan
    world.set_state({"time": t, "qpos": q, "qvel": v, "ctrl": u})  # MuJoCo checks states when stepping
    with pytest.raises(sim.MujocoError, match="Nan, Inf or huge value in QPOS at DOF 2"):
        world.step(1)
    world.set_qpos(sim.VIEWING_Q)  # the world is usable afterwards
    world.step(10)


def test_an_unstable_simulation_raises_with_mujocos_text(world):
    world.set_qpos(sim.VIEWING_Q)
    st = world.get_state()
    st["qvel"] = np.full(7, 1e11)  # beyond MuJoCo's mjMAXVAL: it declares the simulation unstable
    world.set_state(st)
    with pytest.raises(sim.MujocoError, match="QVEL.*unstable|unstable.*QVEL"):
        world.step(1)


def test_a_full_contact_buffer_raises_with_mujocos_text(tmp_path, ik):
    xml = (ROOT / "urdf" / "scene.xml").read_text().replace('nconmax="200"', 'nconmax="1"')
    scene = tmp_path / "scene.xml"
    scene.write_text(xml)
    world = sim.World(scene)
    top = world.pixel_to_world(*board_center())
    # The stylus sunk 3 cm through the phone into the table: more contacts than one.
    world.set_qpos(solve(ik, top + [0, 0, -0.001]))
    q = solve(ik, top + [0, 0, -0.03])
    with pytest.raises(sim.MujocoError, match="(?i)contact"):
        world.set_qpos(q)
        world.step(5)


def test_load_errors_carry_mujocos_text(tmp_path):
    with pytest.raises(FileNotFoundError, match="scene"):
        sim.World(tmp_path / "missing.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text((ROOT / "urdf" / "scene.xml").read_text().replace('type="hinge"', 'type="hinje"', 1))
    with pytest.raises(RuntimeError, match="hinje"):
        sim.World(bad)


def test_bad_inputs_are_value_errors(world):
    with pytest.raises(ValueError, match="expected 7"):
        world.step(1, ctrl=np.zeros(6))
    with pytest.raises(ValueError, match="not finite"):
        world.step(1, ctrl=np.full(7, np.nan))
    with pytest.raises(ValueError, match="no camera named 'eye'.*right_hand_camera"):
        world.render("eye", 10, 10)
    with pytest.raises(ValueError, match="outside"):
        world.render("overview", 5000, 10)
    with pytest.raises(ValueError, match="1380 x 640 x 3"):
        world.set_screen(np.zeros((10, 10, 3), np.uint8))


# ------------------------------------------------------------------------ several worlds
def test_several_worlds_render_their_own_screens():
    a, b = sim.World(), sim.World()
    a.set_screen(np.full((1380, 640, 3), (255, 0, 0), np.uint8))
    b.set_screen(np.full((1380, 640, 3), (0, 0, 255), np.uint8))
    for _ in range(2):  # interleaved: each render makes its own context current
        ia, ib = a.render("phone_top", 64, 48), b.render("phone_top", 64, 48)
        centre_a, centre_b = ia[24, 32].astype(int), ib[24, 32].astype(int)
        assert centre_a[0] > 200 and centre_a[2] < 60
        assert centre_b[2] > 200 and centre_b[0] < 60


def test_worlds_render_in_parallel_threads():
    """World.render releases the GIL; each world's GL context is made current on the calling thread."""
    import threading

    worlds = [sim.World(game=game.Game(seed=s)) for s in (0, 1)]
    for w in worlds:
        w.set_qpos(sim.VIEWING_Q)
    reference = [w.hand_image(160, 100) for w in worlds]
    out = {}

    def work(i):
        out[i] = [worlds[i].hand_image(160, 100) for _ in range(10)]

    threads = [threading.Thread(target=work, args=(i,)) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not np.array_equal(reference[0], reference[1])
    assert all(np.array_equal(img, reference[i]) for i in (0, 1) for img in out[i])


def _render_in_worker(seed):
    w = sim.World(game=game.Game(seed=seed))
    w.set_qpos(sim.VIEWING_Q)
    return w.hand_image(160, 100).astype(np.int64).sum(), w.render_backend


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_one_world_per_process_in_a_pool(method):
    with mp.get_context(method).Pool(2) as pool:
        results = pool.map(_render_in_worker, [0, 1, 0])
    assert results[0] == results[2]  # same seed, same picture
    assert results[0] != results[1]
    assert {r[1] for r in results} == {"osmesa"}


def test_egl_backend_when_asked():
    """MUJOCO_GL=egl renders through EGL (a GPU's driver, or Mesa's on a CPU) the same picture."""
    code = ("import numpy as np\nfrom baxter2048 import sim\nw = sim.World()\nw.set_qpos(sim.VIEWING_Q)\n"
            "img = w.hand_image(160, 100)\nprint(w.render_backend, int(img.astype(np.int64).sum()))\n")
    egl = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "MUJOCO_GL": "egl"})
    if egl.returncode != 0 and "EGL" in egl.stderr:
        pytest.skip(f"no usable EGL here: {egl.stderr.strip().splitlines()[-1]}")
    osmesa = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            env={**os.environ, "MUJOCO_GL": "osmesa"})
    backend, total = egl.stdout.split()
    assert backend == "egl" and osmesa.stdout.split()[0] == "osmesa"
    assert abs(int(total) - int(osmesa.stdout.split()[1])) / int(total) < 0.01


# ------------------------------------------------------------------------ the ground-truth fence
TRUTH = {
    "game": lambda w: w.game,
    "moves": lambda w: w.moves,
    "touches": lambda w: w.touches(),
    "touch_samples": lambda w: w.touch_samples(),
    "touching": lambda w: w.touching,
    "screen_frame": lambda w: w.screen_frame,
    "pixel_to_world": lambda w: w.pixel_to_world(10, 10),
    "world_to_pixel": lambda w: w.world_to_pixel([0.7, -0.4, -0.19]),
    "phone body_pose": lambda w: w.body_pose("phone"),
    "screen geom_pose": lambda w: w.geom_pose("screen"),
    "glass geom_pose": lambda w: w.geom_pose("screen_display"),
    "camera_pose": lambda w: w.camera_pose(),
    "overview render": lambda w: w.render(sim.OVERVIEW_CAMERA, 64, 48),
    "reality": lambda w: w.reality,
}


@pytest.mark.parametrize("name", sorted(TRUTH))
def test_ground_truth_raises_on_the_robot_side_and_not_for_the_referee(name):
    world = sim.World(game=game.Game(seed=5))
    TRUTH[name](world)  # the world's side reads it
    with world.robot_side():
        with pytest.raises(sim.GroundTruthError, match="ground truth; the robot side may not read it"):
            TRUTH[name](world)
        with world.referee():
            TRUTH[name](world)
        with pytest.raises(sim.GroundTruthError):
            TRUTH[name](world)  # the fence is back after the referee
    TRUTH[name](world)


def test_inside_the_fence_stepping_gestures_and_the_hand_camera_work(ik):
    g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 0, 0, 0], [0, 4, 0, 0], [0, 0, 0, 0]]), seed=1)
    world = sim.World(game=g)
    c = board_center()
    world.set_qpos(solve(ik, world.pixel_to_world(*c) + [0, 0, 0.025]))
    plan = scripted_swipe(world, ik, c, (c[0] - 150, c[1]))
    before = world.hand_image(160, 100)
    with world.robot_side():
        touches = world.follow(plan)  # the swipe left reaches the game
        with pytest.raises(sim.GroundTruthError):
            len(touches)
        world.step(10, ctrl=world.qpos)
        assert world.qpos.shape == (7,) and world.time > 0 and len(world.joint_names) == 7
        assert world.camera_intrinsics().shape == (3, 3)
        world.set_qpos(sim.VIEWING_Q)
        after = world.hand_image(160, 100)
    assert g.moves == 1 and g.board[0, 0] == 4 and world.moves[0][1] == 3
    assert [t.direction for t in world.touches()] == ["left"]
    assert np.abs(after.astype(int) - before).max() > 50


def test_set_body_pose_moves_the_phone_and_its_screen(world):
    phone, frame = world.body_pose("phone"), world.screen_frame
    target = phone.copy()
    target[:2, 3] += [0.02, -0.03]
    world.set_body_pose("phone", target)
    np.testing.assert_allclose(world.body_pose("phone"), target, atol=1e-12)
    np.testing.assert_allclose(world.screen_frame.center, frame.center + [0.02, -0.03, 0], atol=1e-12)
    with pytest.raises(ValueError, match="no body named 'tablet'"):
        world.set_body_pose("tablet", target)
    with pytest.raises(ValueError, match="not a rigid transform"):
        world.set_body_pose("phone", np.diag([2.0, 1, 1, 1]))


# ------------------------------------------------------------------------ one thread at a time
def test_two_threads_on_one_world_raise_instead_of_crashing():
    """The bindings release the GIL inside step and render: a second thread's call while the first is
    inside raises ConcurrentUseError (it used to crash in mj_step). Each thread keeps trying until both
    outcomes have been seen (or 60 s have passed: then the two threads never overlapped)."""
    import threading
    import time

    world = sim.World()
    refused, stepped, errors = [0, 0], [0, 0], []
    deadline = time.monotonic() + 60.0

    def seen_both() -> bool:
        return sum(refused) > 0 and min(stepped) > 0

    def work(i):
        try:
            while not seen_both() and time.monotonic() < deadline:
                try:
                    world.step(200) if i == 0 else world.hand_image(160, 100)
                    stepped[i] += 1
                except sim.ConcurrentUseError as e:
                    assert "a World is used by one thread at a time" in str(e)
                    refused[i] += 1
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert sum(refused) > 0, "the two threads never overlapped"
    assert min(stepped) > 0
    world.step(1)  # the world is still usable
