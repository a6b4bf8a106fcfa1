"""Localization from the hand camera: the board's corners in a simulator render, the board's known
size on the glass and the intrinsics the robot believes -> PnP -> the glass's pose in the world,
compared with the simulator's truth."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import _core, camera_optics, display, game, sim
from baxter2048.reality import Reality

LAYOUT = display.LAYOUT


@pytest.fixture(scope="module")
def world():
    try:
        return sim.World(game=game.Game(seed=3))
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo world here: {exc}")


def board_geometry(frame):
    """(side in m, the board centre's offset from the glass centre along right and up, in m)."""
    x0, y0, x1, y1 = LAYOUT.board_px
    pitch = 2 * frame.half_width / frame.width_px
    centre = (((x0 + x1) / 2) * pitch - frame.half_width, frame.half_height - ((y0 + y1) / 2) * pitch)
    return (x1 - x0) * pitch, centre


def glass_from_board(world, board_in_camera, frame):
    """The glass's estimated centre and axes (right, up, normal) in the world, from the board's pose
    in the camera frame and the camera's pose (the robot would take that from its joints and URDF)."""
    _, (bx, by) = board_geometry(frame)
    t = world.camera_pose() @ camera_optics.MUJOCO_TO_OPENCV @ board_in_camera
    return t[:3, :3] @ np.array([-bx, -by, 0.0]) + t[:3, 3], t[:3, 0], t[:3, 1], t[:3, 2]


def errors(world, localization):
    """(in-plane position error, height error along the normal, yaw error about it, tilt) in mm, deg."""
    truth = world.screen_frame
    centre, right, up, normal = glass_from_board(world, localization.board_in_camera, truth)
    d = centre - np.asarray(truth.center)
    n = np.asarray(truth.normal)
    height = float(d @ n)
    in_plane = float(np.linalg.norm(d - height * n))
    yaw = np.degrees(np.arctan2(right @ np.asarray(truth.up), right @ np.asarray(truth.right)))
    tilt = np.degrees(np.arccos(np.clip(normal @ n, -1.0, 1.0)))
    return 1e3 * in_plane, 1e3 * height, float(yaw), float(tilt)


def localizer(world, k=None, distortion=()):
    side, _ = board_geometry(world.screen_frame)
    k = camera_optics.opencv_intrinsics(world.camera_intrinsics()) if k is None else k
    return _core.vision.ScreenLocalizer(side, k, list(distortion))


# The viewing pose and two others: the camera shifted and turned a little, as the robot's own view
# adapts to where the phone lies.
POSES = [np.zeros(7), np.array([0.03, -0.02, 0.02, 0.03, -0.03, 0.02, 0.05]),
         np.array([-0.04, 0.03, -0.02, -0.02, 0.04, -0.03, -0.06])]


@pytest.mark.parametrize("pose", range(len(POSES)))
def test_pnp_on_a_render_finds_the_glass_where_the_simulator_has_it(world, pose):
    world.set_qpos(sim.VIEWING_Q + POSES[pose])
    loc = localizer(world)
    result = loc.locate(np.ascontiguousarray(world.hand_image()), "rgb")
    assert result.found, result.reason
    in_plane, height, yaw, tilt = errors(world, result)
    # Measured (2026-12-16): at most 0.021 mm in plane, 0.03 mm in height, 0.05 deg yaw, 0.3 deg tilt.
    assert in_plane < 0.2 and abs(height) < 0.2 and abs(yaw) < 0.1 and tilt < 1.0, (in_plane, height, yaw, tilt)
    assert result.rms_px < 0.3


def test_pnp_through_the_nominal_camera_with_its_true_intrinsics_stays_within_a_fraction_of_a_millimetre(world):
    world.set_qpos(sim.VIEWING_Q)
    render = world.hand_image()
    worst = [0.0, 0.0, 0.0]
    for seed in range(4):
        cam = camera_optics.CameraModel(Reality.sample("nominal", seed), world.camera_intrinsics())
        image = cam.see(render, world.camera_pose(), world.screen_frame)
        r = cam.reality.camera
        # A perfect calibration of the true camera: its K and distortion.
        result = localizer(world, cam.true_intrinsics, (r.k1, r.k2, 0.0, 0.0)).locate(image, "rgb")
        assert result.found, result.reason
        in_plane, height, yaw, _ = errors(world, result)
        worst = [max(worst[0], in_plane), max(worst[1], abs(height)), max(worst[2], abs(yaw))]
    assert worst[0] < 0.5 and worst[1] < 0.5 and worst[2] < 0.2, worst


def test_a_wrong_focal_length_belief_shows_as_a_height_error_in_proportion(world):
    # PnP sees a board of known size: a camera whose true focal length is 2 % longer than believed
    # makes the board look 2 % nearer -- the height error the touch refinement must take out.
    world.set_qpos(sim.VIEWING_Q)
    render = world.hand_image()
    believed = localizer(world)
    settings = _core.vision.OpticsSettings()
    settings.focal_scale = 1.02
    k = camera_optics.opencv_intrinsics(world.camera_intrinsics())
    image = _core.vision.CameraOptics(k, render.shape[1], render.shape[0]).apply(render, settings, "rgb")
    result = believed.locate(image, "rgb")
    assert result.found, result.reason
    _, height, yaw, _ = errors(world, result)
    distance = float(np.asarray(world.camera_pose())[2, 3] - world.screen_frame.center[2])
    assert height == pytest.approx(distance * (1 - 1 / 1.02) * 1e3, abs=0.3)
    assert abs(yaw) < 0.1  # the yaw does not care


def test_localizing_the_same_image_again_gives_the_same_pose(world):
    """The localizer keeps no state between calls (its time is measured by `bench localize`, not here)."""
    world.set_qpos(sim.VIEWING_Q)
    image = np.ascontiguousarray(world.hand_image())
    loc = localizer(world)
    first = loc.locate(image, "rgb")
    assert first.found, first.reason
    for _ in range(3):
        again = loc.locate(image, "rgb")
        assert again.found
        np.testing.assert_array_equal(np.asarray(again.board_in_camera), np.asarray(first.board_in_camera))


def test_no_board_in_view_is_not_a_localization(world):
    result = localizer(world).locate(np.full((400, 640, 3), 90, np.uint8), "rgb")
    assert not result.found
    assert "board not found" in result.reason


def test_camera_moves_go_round_when_the_wrist_would_sweep_the_stylus_into_the_glass():
    # A phone far off and turned (a `hard` draw): the roll of the wrist between two calibration views
    # takes the straight joint path's stylus tip below the glass; Body.move_clear lifts over it, and
    # the world's glass is not touched.
    from baxter2048.policy import make_agent
    from baxter2048.robot.localize import CALIBRATION_VIEWS
    from baxter2048.robot.player import RobotPlayer

    player = RobotPlayer(make_agent("random"), seed=0, reality=Reality.sample("hard", 4000000))
    world, body, localizer = player.body.world, player.body, player.localizer
    board = player.model.geometry.board_pose(world.screen_frame)
    player.model.place_phone(board)  # as if localized exactly
    q_view = localizer.view_q(board)
    (_, s0, r0, roll0), (_, s1, r1, roll1) = CALIBRATION_VIEWS[:2]
    q_a = localizer.view_q(board, s0, r0, roll0, seed=q_view)
    q_b = localizer.view_q(board, s1, r1, roll1, seed=q_view)
    assert body.tip_clearance(q_a, q_b) < 0.0  # straight in joint space: through the glass
    body.move_clear(q_a)
    touches = len(world.touches())
    body.move_clear(q_b)
    assert len(world.touches()) == touches
    assert np.abs(body.joints()[0] - q_b).max() < 0.02


@pytest.mark.parametrize("seed", [86, 25])
def test_a_square_board_is_found_the_right_way_up(seed):
    # `hard` worlds: 86's phone is turned 43 degrees (the extractor's corner order is a quarter turn off
    # in the image), 25's lies at the picture's top edge with the stylus over the page above the board.
    # Without telling the page from the phone's edge, their boards were found 90 and 180 degrees off.
    from baxter2048.policy import make_agent
    from baxter2048.robot.player import RobotPlayer

    player = RobotPlayer(make_agent("random"), seed=0, reality=Reality.sample("hard", seed))
    with player.body.world.robot_side():
        player.localize()
    with player.body.world.referee():
        truth = player.model.geometry.board_pose(player.body.world.screen_frame)
    estimate = player.localizer.estimate.board_pose
    assert np.degrees(np.arccos(np.clip(estimate[:3, 0] @ truth[:3, 0], -1, 1))) < 1.0


@pytest.mark.parametrize("away", [(1.0, 0.0), (0.0, 1.0), (-0.7, 0.7)])
def test_orbiting_the_board_moves_the_camera_towards_what_was_not_read_and_keeps_the_board_in_view(away):
    # A re-capture away from a glare patch goes round the board's centre: the camera moves along the
    # image direction asked for, by the angle times the viewing distance, still aimed at the board.
    from baxter2048.policy import make_agent
    from baxter2048.robot.localize import GLARE_ORBIT_STEP_RAD
    from baxter2048.robot.player import RobotPlayer

    player = RobotPlayer(make_agent("random"), seed=0)
    body, localizer = player.body, player.localizer
    with body.world.robot_side():
        board = localizer.locate().board_pose
    q0 = localizer.view_q(board)
    cam0 = body.camera_pose(q0)
    distance = np.linalg.norm(cam0[:3, 3] - board[:3, 3])
    centre0 = localizer.predicted_corners(q0).mean(axis=0)
    direction = np.asarray(away) / np.linalg.norm(away)
    for steps in (1, 2):
        q = localizer.orbit_q(np.asarray(away), steps * GLARE_ORBIT_STEP_RAD, seed=q0)
        moved = body.camera_pose(q)[:3, 3] - cam0[:3, 3]
        along = cam0[:3, :2].T @ moved  # in the image's x right, y down at the first view
        expected = distance * steps * GLARE_ORBIT_STEP_RAD
        assert along @ direction > 0.9 * expected, (along, expected)
        assert np.linalg.norm(along - (along @ direction) * direction) < 0.1 * expected
        corners = localizer.predicted_corners(q)
        assert np.linalg.norm(corners.mean(axis=0) - centre0) < 5.0  # px: aimed at the board's centre
    with pytest.raises(ValueError):
        localizer.orbit_q(np.zeros(2), GLARE_ORBIT_STEP_RAD)


@pytest.mark.parametrize("seed", [256, 398])
def test_a_glare_patch_over_the_board_at_the_viewing_pose_is_gone_round(seed):
    # `hard` worlds whose lamp, nearly overhead, mirrors in the glass over the board's middle from the
    # viewing pose and from 2 cm beside it (a patch of sigma 18-20 mm at 1.2-1.3 times full scale): the
    # board is seen from the first view only, where it lies aside in the picture. The camera goes round
    # the board's centre, away from the patch, and the calibration views missed straight over the board
    # are taken from there too (398 without its rolled view: the phone 2.4 mm off).
    from baxter2048 import robot
    from baxter2048.robot.referee import phone_errors

    world = sim.World(reality=Reality.sample("hard", seed))
    model = robot.RobotModel(scene=world.scene)
    settings = robot.RobotSettings(planner_threads=1)
    body = robot.Body(world, model, settings)
    localizer = robot.Localizer(body, model, settings.localize)
    with world.robot_side():
        estimate = localizer.locate()
        body.move_clear(localizer.viewing_q(estimate.board_pose))
        _, straight = localizer.look()
    assert not straight.found  # the patch hides the board from straight over it
    with world.referee():
        errors = phone_errors(model.geometry.screen(model.board), world.screen_frame, model.nominal_screen)
    assert errors["position_error_mm"] < 1.0
    assert errors["height_error_mm"] < 0.5


def test_the_stylus_keeps_clear_of_a_tilted_phone_between_the_calibration_views():
    # The game and world of `evaluate --robot --reality hard` game 4,000,034: its phone 34 mm off its
    # nominal spot and tilted 13 degrees on a stand. The moves between the calibration views are judged
    # against the glass as the robot now believes it, not where the model's phone last lay (flat, at the
    # nominal spot), which had the stylus drag 27 mm across the real glass at 8.9 N on its way to the
    # rolled view.
    from baxter2048.policy import make_agent
    from baxter2048.robot.player import RobotPlayer

    player = RobotPlayer(make_agent("random"), seed=4000034, reality=Reality.sample("hard", 4000034))
    world = player.body.world
    with world.robot_side():
        player.localize()
    touches = world.touches()
    assert touches  # the touch refinement felt the glass
    assert not [t for t in touches if t.unsafe]
    assert max(np.hypot(t.x_up - t.x_down, t.y_up - t.y_down) for t in touches) < 10.0  # px: taps, no drag
