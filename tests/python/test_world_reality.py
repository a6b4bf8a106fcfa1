"""The world applies a drawn reality: the phone where it was drawn, the camera at its true mount and
through its true optics, the ambient light, the screen's brightness and the app's timing; an ideal
reality is today's world bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from baxter2048 import control, display, game, reality, sim
from test_sim import board_center, scripted_swipe, solve


@pytest.fixture(scope="module")
def ik():
    settings = control.ArmIkSettings()
    settings.position_tolerance, settings.axis_tolerance, settings.posture_weight = 1e-7, 1e-6, 1e-5
    return control.stylus_ik(sim.World(), settings)


def custom(level="nominal", **changes) -> reality.Reality:
    """The ideal reality with some fields changed: custom(**{"light.ambient": 0.5})."""
    base = reality.Reality.sample("ideal", 0).to_json()
    values = {g: dict(base[g]) for g in reality.GROUPS}
    for key, value in changes.items():
        group, name = key.split(".")
        assert name in values[group], key
        values[group][name] = float(value)
    return reality.Reality(level, 0, values)


def swipe_left(world, ik, stop_at_lift=False):
    """A scripted swipe to the left from the board's centre; with stop_at_lift, stepping stops at the
    knot where the touch lifts (the app's animation has just begun)."""
    c = board_center()
    world.set_qpos(solve(ik, world.pixel_to_world(*c) + [0, 0, 0.025]))
    plan = scripted_swipe(world, ik, c, (c[0] - 150, c[1]))
    if not stop_at_lift:
        return world.follow(plan)
    for u in plan:
        touches = world.step(6, ctrl=u)
        if touches:
            return touches
    raise AssertionError("the swipe registered no touch")


# ------------------------------------------------------------------------ ideal = today
def test_an_ideal_reality_is_todays_world_bit_for_bit(ik):
    """Three worlds play the same swipes: without a reality, with a drawn ideal one, and a reference
    that draws its screen the way the world always did (display.draw_game uploaded after each move).
    Every hand-camera image, third-person render, board, score and touch is the same."""
    board = np.array([[2, 0, 0, 2], [0, 4, 0, 0], [0, 0, 0, 4], [8, 0, 0, 0]])
    games = [game.Game.from_board(board, seed=1) for _ in range(3)]
    worlds = [sim.World(game=games[0]), sim.World(game=games[1], reality=reality.Reality.sample("ideal", 9)),
              sim.World(game=games[2])]
    ref = worlds[2]
    for _ in range(2):
        shots = []
        for w in worlds:
            touches = swipe_left(w, ik)
            if w is ref:
                w.set_screen(display.draw_game(w.game))
            w.set_qpos(sim.VIEWING_Q)
            shots.append((w.hand_image(), w.render(sim.OVERVIEW_CAMERA, 160, 120), w.render("phone_top", 160, 120),
                          w.game.board, w.game.score, [(t.gesture, t.time_up) for t in touches], w.time))
        for other in shots[1:]:
            for a, b in zip(shots[0], other):
                assert np.array_equal(np.asarray(a), np.asarray(b))
    assert games[0].moves == 2
    np.testing.assert_array_equal(worlds[1].body_pose("phone"), worlds[0].body_pose("phone"))
    np.testing.assert_array_equal(worlds[1].camera_pose(), worlds[0].camera_pose())


# ------------------------------------------------------------------------ the phone
def test_the_phone_lies_at_its_drawn_offset():
    r = reality.Reality.sample("nominal", seed=4)
    nominal, true = sim.World(), sim.World(reality=r)
    f0, f1 = nominal.screen_frame, true.screen_frame
    assert r.phone.tilt_deg == 0 and abs(r.phone.x_mm) > 1 and abs(r.phone.yaw_deg) > 1
    np.testing.assert_allclose(f1.center - f0.center, [r.phone.x_mm / 1e3, r.phone.y_mm / 1e3, 0], atol=1e-12)
    yaw = math.degrees(math.atan2(f1.right[1], f1.right[0]) - math.atan2(f0.right[1], f0.right[0]))
    assert yaw == pytest.approx(r.phone.yaw_deg, abs=1e-9)
    np.testing.assert_allclose(f1.normal, [0, 0, 1], atol=1e-12)


def test_a_tilted_phone_rests_on_its_bottom_edge():
    r = custom("hard", **{"phone.tilt_deg": 15.0, "phone.yaw_deg": 30.0})
    nominal, true = sim.World(), sim.World(reality=r)
    f0, f1 = nominal.screen_frame, true.screen_frame
    assert math.degrees(math.acos(f1.normal[2])) == pytest.approx(15.0, abs=1e-9)
    assert f1.center[2] > f0.center[2] + 0.01  # the top raised: the centre 1.9 cm up
    # The phone's box: its lowest corners touch the table (where they lay), no corner goes under it.
    half = nominal.core.geom_size("phone_body")
    corners = np.array([[sx * half[0], sy * half[1], sz * half[2], 1] for sx in (-1, 1) for sy in (-1, 1)
                        for sz in (-1, 1)]).T
    table = (nominal.geom_pose("phone_body") @ corners)[2].min()
    low = (true.geom_pose("phone_body") @ corners)[2]
    assert low.min() == pytest.approx(table, abs=1e-12)
    assert np.sum(np.isclose(low, table, atol=1e-12)) == 2  # the bottom edge, and only it


# ------------------------------------------------------------------------ the camera
def test_the_hand_camera_sits_at_its_true_mount():
    r = reality.Reality.sample("nominal", seed=2)
    c = r.camera
    nominal, true = sim.World(), sim.World(reality=r)
    for w in (nominal, true):
        w.set_qpos(sim.VIEWING_Q)
    offset = np.linalg.inv(nominal.camera_pose()) @ true.camera_pose()
    expected = sim.mount_offset(c.mount_x_mm, c.mount_y_mm, c.mount_z_mm, c.mount_roll_deg, c.mount_pitch_deg,
                                c.mount_yaw_deg)
    np.testing.assert_allclose(offset, expected, atol=1e-12)
    assert 0.1 < np.linalg.norm(offset[:3, 3]) * 1e3 < 3.5
    np.testing.assert_array_equal(true.camera_intrinsics(), nominal.camera_intrinsics())  # what the robot believes


def test_hand_images_go_through_the_true_camera_reproducibly():
    r = reality.Reality.sample("nominal", seed=6)
    worlds = [sim.World(game=game.Game(seed=1), reality=r) for _ in range(2)]
    for w in worlds:
        w.set_qpos(sim.VIEWING_Q)
    a = [worlds[0].hand_image() for _ in range(2)]
    b = [worlds[1].hand_image() for _ in range(2)]
    pinhole = worlds[0].core.render(sim.HAND_CAMERA, *sim.HAND_CAMERA_SIZE)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)), "the same reality seed, the same frames"
    assert not np.array_equal(a[0], a[1]), "each frame has its own noise"
    assert np.abs(a[0].astype(int) - pinhole).mean() > 2


def test_a_moving_camera_blurs_along_its_motion():
    r = custom(**{"camera.exposure_ms": 20.0})
    w = sim.World(reality=r)
    w.set_qpos(sim.VIEWING_Q)
    w.hand_image()
    assert w._cameras[sim.HAND_CAMERA_SIZE].last_settings.blur_dx_px == 0.0
    state = w.get_state()
    state["qvel"] = np.r_[0.3, np.zeros(6)]  # s0 turns: the camera sweeps sideways over the phone
    w.set_state(state)
    w.hand_image()
    s = w._cameras[sim.HAND_CAMERA_SIZE].last_settings
    assert math.hypot(s.blur_dx_px, s.blur_dy_px) > 3


# ------------------------------------------------------------------------ the light and the screen
def test_the_ambient_light_and_the_screens_brightness_are_the_drawn_ones():
    dim, dark_screen, bright = (sim.World(reality=custom(**{"light.ambient": 0.4})),
                                sim.World(reality=custom(**{"light.screen_brightness": 0.5})), sim.World())
    np.testing.assert_allclose(np.asarray(dim.core.ambient_light), 0.4 * np.asarray(bright.core.ambient_light),
                               rtol=1e-6)
    for w in (dim, dark_screen, bright):
        w.set_qpos(sim.VIEWING_Q)
    table = (slice(0, 40), slice(0, 40))  # a corner of the image: the table
    board = (slice(150, 250), slice(260, 380))  # the middle: the screen
    i_dim, i_dark, i_bright = (w.hand_image().astype(float) for w in (dim, dark_screen, bright))
    assert i_dim[table].mean() < 0.95 * i_bright[table].mean()
    assert i_dark[board].mean() < 0.85 * i_bright[board].mean()
    assert i_dark[table].mean() == pytest.approx(i_bright[table].mean(), rel=1e-3)


def test_brightness_scales_linear_light():
    lut = sim.brightness_lut(0.5)
    assert sim.brightness_lut(1.0) is None and lut[0] == 0 and lut[255] == 188  # 0.5 ** (1 / 2.4) * 1.055 ...
    assert np.all(np.diff(lut.astype(int)) >= 0)


# ------------------------------------------------------------------------ the app
def test_the_screen_is_redrawn_at_render_time_while_the_app_animates(ik):
    g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 4, 0, 0], [0, 0, 0, 4], [8, 0, 0, 0]]), seed=1)
    w = sim.World(game=g, reality=custom(**{"app.slide_ms": 100.0, "app.pop_ms": 200.0}))
    uploads = []
    upload = w._upload
    w._upload = lambda rgb: (uploads.append(rgb.copy()), upload(rgb))
    touches = swipe_left(w, ik, stop_at_lift=True)
    assert g.moves == 1 and w.time - touches[0].time_up < 0.02
    frames = []
    for _ in range(3):
        w.render("phone_top", 32, 24)
        w.render("phone_top", 32, 24)  # the same instant: no new upload
        frames.append(len(uploads))
        w.step(10)  # 20 ms: a new animation frame
    assert frames == [1, 2, 3]
    assert not np.array_equal(uploads[0], display.draw_game(g)), "the tiles are still sliding"
    w.step(200)  # 0.4 s: settled
    w.render("phone_top", 32, 24)
    w.render("phone_top", 32, 24)
    assert len(uploads) == 4 and np.array_equal(uploads[-1], display.draw_game(g))


def test_a_banner_covers_the_top_third_for_its_drawn_time(ik):
    r = custom(**{"app.overlay_prob": 1.0, "app.overlay_min_s": 0.5, "app.overlay_max_s": 0.5})
    g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 4, 0, 0], [0, 0, 0, 4], [8, 0, 0, 0]]), seed=1)
    w = sim.World(game=g, reality=r)
    shown = []
    upload = w._upload
    w._upload = lambda rgb: (shown.append(rgb.copy()), upload(rgb))
    touches = swipe_left(w, ik, stop_at_lift=True)
    w.render("phone_top", 32, 24)
    h = w.screen_size[1]
    settled = display.draw_game(g)
    assert np.abs(shown[-1][: h // 3].astype(int) - settled[: h // 3]).mean() > 50
    w.step(int(round((touches[0].time_up + 0.5 - w.time) / w.timestep)) + 1)
    w.render("phone_top", 32, 24)
    assert np.array_equal(shown[-1], settled)


def test_set_screen_holds_until_show_game():
    w = sim.World(game=game.Game(seed=3))
    red = np.zeros((*w.screen_size[::-1], 3), np.uint8)
    red[..., 0] = 255
    w.set_screen(red)
    assert w.render("phone_top", 32, 24)[12, 16, 2] < 60
    w.step(5)
    assert w.render("phone_top", 32, 24)[12, 16, 2] < 60, "the app does not draw over it"
    w.show_game()
    assert w.render("phone_top", 32, 24)[12, 16, 2] > 150


def test_a_reality_must_be_a_reality():
    with pytest.raises(TypeError, match="reality must be a baxter2048.reality.Reality"):
        sim.World(reality="nominal")


def test_a_swipe_on_the_moved_phone_lands_where_its_screen_now_is(ik):
    """The touchscreen follows the placed phone: a swipe planned on the true screen frame registers at
    the pixels it was aimed at."""
    r = custom(**{"phone.x_mm": 30.0, "phone.y_mm": -25.0, "phone.yaw_deg": 15.0})
    g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 4, 0, 0], [0, 0, 0, 4], [8, 0, 0, 0]]), seed=1)
    w = sim.World(game=g, reality=r)
    touches = swipe_left(w, ik)
    c = board_center()
    assert [t.direction for t in touches] == ["left"] and g.moves == 1
    assert abs(touches[0].x_down - c[0]) < 3 and abs(touches[0].y_down - c[1]) < 3
    assert abs(touches[0].x_up - (c[0] - 150)) < 6
