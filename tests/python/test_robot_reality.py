"""The robot in a world that is not what it believes: it finds the phone with its camera and its feel
(never the world's truth), plans on its own model, and reads the app honestly."""

from __future__ import annotations

import json

import numpy as np
import pytest
from baxter2048 import cli, game, policy, robot, sim
from baxter2048.reality import Reality
from baxter2048.robot import camera_fit, touch
from baxter2048.robot.referee import phone_errors


def rotation_z(deg: float) -> np.ndarray:
    return camera_fit.rotation(np.array([0.0, 0.0, np.radians(deg)]))


def move_phone(world, dx_m: float, dy_m: float, yaw_deg: float) -> None:
    """World side: the phone moved on the table and turned about its screen's centre."""
    with world.referee():
        pose = np.asarray(world.body_pose("phone"), dtype=np.float64).copy()
    pose[:3, :3] = rotation_z(yaw_deg) @ pose[:3, :3]
    pose[:3, 3] += [dx_m, dy_m, 0.0]
    world.set_body_pose("phone", pose)


class Recorder:
    """A witness that only counts the body's calls."""

    def __init__(self):
        self.calls = 0

    def arm_moved(self):
        self.calls += 1

    def captured(self, rgb):
        pass

    def before_swipe(self):
        pass

    def swiped(self, result):
        pass


def localize(world):
    model = robot.RobotModel(scene=world.scene)
    body = robot.Body(world, model, witness=Recorder())
    localizer = robot.Localizer(body, model)
    with world.robot_side():
        estimate = localizer.locate()
    with world.referee():
        truth = world.screen_frame
    return estimate, model, truth


def test_the_robot_finds_a_moved_phone_through_a_mis_mounted_camera_to_a_tenth_of_a_millimetre():
    world = sim.World()
    move_phone(world, 0.03, -0.025, 15.0)
    # The hand camera 1.5 mm and 0.4 degrees off its calibrated mount (the robot believes the URDF's).
    mount = np.asarray(world.core.camera_mount(sim.HAND_CAMERA), dtype=np.float64).copy()
    mount[:3, 3] += [0.0015, -0.001, 0.001]
    mount[:3, :3] = mount[:3, :3] @ camera_fit.rotation(np.radians([0.3, -0.2, 0.4]))
    world.core.set_camera_mount(sim.HAND_CAMERA, mount)
    estimate, model, truth = localize(world)
    errors = phone_errors(model.geometry.screen(estimate.board_pose), truth, model.nominal_screen)
    single = phone_errors(model.geometry.screen(estimate.single_view_pose), truth, model.nominal_screen)
    assert errors["true_offset_mm"] == pytest.approx(np.hypot(30, 25), abs=0.5)
    # Measured: 0.02 mm, 0.01 deg, 0.05 mm; one view's PnP alone is off by millimetres.
    assert errors["position_error_mm"] < 0.2 and errors["yaw_error_deg"] < 0.1 and errors["height_error_mm"] < 0.15
    assert single["position_error_mm"] > 0.5 or single["height_error_mm"] > 0.5
    assert estimate.views >= 6 and len(estimate.contacts) == 3
    with world.referee():
        assert all(t.gesture < 0 and not t.unsafe for t in world.touches())  # the feeling made no gesture


def test_touch_feels_the_glass_where_it_is_not_where_it_was_believed_without_a_gesture():
    world = sim.World()
    model = robot.RobotModel(scene=world.scene)
    body = robot.Body(world, model, witness=Recorder())
    board = model.nominal_board
    with world.robot_side():
        for (x, y), believed_off in zip(robot.localize.TOUCH_POINTS_PX, (0.002, -0.0015, 0.0)):
            point = model.geometry.point(board, x, y)
            contact = touch.feel(body, point + believed_off * board[:3, 2], board[:3, 2])
            assert abs((contact.point - point) @ board[:3, 2]) < 1e-4  # measured 0.045 mm
            assert 0.5 < contact.peak_force_n < 1.5
    with world.referee():
        touches = world.touches()
    # The second point's glass lies 1.5 mm over the belief: its first descent, from 1.8 mm over the
    # belief, presses from its first samples and is made again from higher up (a fourth touch).
    assert len(touches) == 4 and all(t.gesture < 0 and not t.unsafe for t in touches)


def test_touch_started_in_the_glass_descends_again_from_higher_up():
    # The glass 3 mm over the belief: the descent begins 1.2 mm into it, and its first samples, which
    # should be the free line, already press.
    world = sim.World()
    model = robot.RobotModel(scene=world.scene)
    body = robot.Body(world, model, witness=Recorder())
    board = model.nominal_board
    point = model.geometry.point(board, *robot.localize.TOUCH_POINTS_PX[0])
    with world.robot_side():
        contact = touch.feel(body, point - 0.003 * board[:3, 2], board[:3, 2])
    assert abs((contact.point - point) @ board[:3, 2]) < 1e-4
    with world.referee():
        touches = world.touches()
    assert len(touches) == 2 and not any(t.unsafe or t.gesture >= 0 for t in touches)


def test_touch_feels_the_glass_through_an_arm_that_sags_against_its_gravity_model():
    # Nominal seed 1000000's arm is 15 % lighter than its controllers' gravity model, its encoders
    # noisy (0.08 mrad) and its joints loose (0.17 mrad backlash): the tip lands 2.4 mm above where
    # it is sent.
    world = sim.World(reality=Reality.sample("nominal", 1_000_000))
    model = robot.RobotModel(scene=world.scene)
    body = robot.Body(world, model, witness=Recorder())
    with world.referee():
        board = model.geometry.board_pose(world.screen_frame)
    point = model.geometry.point(board, 120, 200)
    with world.robot_side():
        contact = touch.feel(body, point + 0.0005 * board[:3, 2], board[:3, 2])
    assert abs((contact.point - point) @ board[:3, 2]) < 1.5e-4  # measured 0.03 mm
    assert contact.sag @ board[:3, 2] > 0.001


def test_touch_that_feels_nothing_fails_saying_where():
    world = sim.World()
    model = robot.RobotModel(scene=world.scene)
    body = robot.Body(world, model, witness=Recorder())
    board = model.nominal_board
    point = model.geometry.point(board, 120, 200) + 0.02 * board[:3, 2]  # believed 2 cm above the glass
    with world.robot_side(), pytest.raises(robot.RobotFailure, match="no contact felt"):
        touch.feel(body, point, board[:3, 2])


def test_camera_fit_separates_the_board_from_the_camera_errors_where_one_view_cannot():
    rng = np.random.default_rng(4)
    k = np.array([[403.8, 0.0, 319.5], [0.0, 403.8, 199.5], [0.0, 0.0, 1.0]])
    side = 0.056
    board = np.eye(4)
    board[:3, :3] = rotation_z(12.0) @ np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    board[:3, 3] = [0.74, -0.38, -0.191]
    truth_k = k.copy()
    truth_k[0, 0] *= 1.018
    truth_k[1, 1] *= 1.018
    truth_k[:2, 2] += [5.0, -4.0]
    correction = camera_fit.transform(np.radians([0.4, -0.3, 0.45]), np.array([0.0018, -0.0012, 0.0015]))
    look = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    views = []
    for shift, tilt, roll in [((0, 0, 0), (0, 0), 0), ((0, 0, 0.05), (0, 0), 0), ((0, 0, 0), (0, 0), np.pi),
                              ((-0.06, 0, 0), (0, 0), 0), ((0.06, 0, 0), (0, 0), 0), ((0, 0, 0), (0.25, 0), 0),
                              ((0, 0, 0), (0, 0.25), 0)]:
        cam = np.eye(4)
        cam[:3, :3] = camera_fit.rotation(np.r_[tilt, 0.0]) @ look @ camera_fit.rotation(np.array([0, 0, roll]))
        cam[:3, 3] = board[:3, 3] - 0.17 * cam[:3, 2] + cam[:3, :3] @ np.asarray(shift, float)
        seen = camera_fit.predict(board, cam @ correction, truth_k, side, 0.02, 0.0) + rng.normal(0, 0.2, (4, 2))
        views.append(camera_fit.View(cam, seen))
    start = board.copy()
    start[:3, 3] += [0.002, -0.002, 0.003]
    touches = np.array([board[:3, :3] @ p + board[:3, 3] for p in ([-0.02, 0.045, 0], [0.02, 0.045, 0], [0, -0.05, 0])])
    one = camera_fit.fit(views[:1], k, side, start, fit_camera=False)
    every = camera_fit.fit(views, k, side, start, touches)
    assert np.linalg.norm(one.board_pose[:3, 3] - board[:3, 3]) > 1e-3
    assert np.linalg.norm(every.board_pose[:3, 3] - board[:3, 3]) < 1e-4
    assert every.rms_px < 0.3  # the camera's errors explained (focal length, mount and k1 share the rest)


def test_corner_order_follows_a_rolled_camera():
    predicted = np.array([[10.0, 10.0], [20.0, 10.0], [20.0, 20.0], [10.0, 20.0]])
    rolled = predicted[[2, 3, 0, 1]]  # the extractor lists the image's TL first: the board's BR
    assert np.array_equal(camera_fit.order_corners(rolled, predicted), predicted)


class Probe:
    """An agent that, at every move, tries the world's ground-truth accessors from the robot's side."""

    def __init__(self, world, inner):
        self.world, self.inner = world, inner
        self.refused: set[str] = set()

    def reset(self):
        self.inner.reset()

    def act(self, board):
        w = self.world
        for name, read in [("game", lambda: w.game), ("touches", lambda: w.touches()),
                           ("touch_samples", lambda: w.touch_samples()), ("screen_frame", lambda: w.screen_frame),
                           ("phone", lambda: w.body_pose("phone")), ("glass", lambda: w.geom_pose("screen")),
                           ("reality", lambda: w.reality), ("camera_pose", lambda: w.camera_pose())]:
            try:
                read()
            except sim.GroundTruthError:
                self.refused.add(name)
        return self.inner.act(board)


def test_at_nominal_the_robot_side_cannot_read_the_truth_and_the_game_completes():
    player = robot.RobotPlayer(policy.Expectimax(), seed=1, agent_name="expectimax",
                               reality=Reality.sample("nominal", 1))
    probe = Probe(player.body.world, player.agent)
    player.agent = probe
    rep = player.play(max_moves=4, progress=False)
    assert probe.refused == {"game", "touches", "touch_samples", "screen_frame", "phone", "glass", "reality",
                             "camera_pose"}
    assert rep.failure is None, rep.failure
    assert rep.moves_applied == 4 and rep.misreads_applied == 0 and rep.unsafe_touches == 0
    assert rep.repeated_gestures == 0 and rep.wrong_gestures == 0
    g, agent = game.Game(1), policy.Expectimax()
    for m in rep.moves:  # the simulator's game, move for move
        assert np.array_equal(g.board, np.array(m.true_board)) and agent.act(g.board) == m.action
        g.step(m.action)
    assert rep.reality["level"] == "nominal" and rep.reality["phone"]["position_error_mm"] < 1.0


def test_a_phone_out_of_reach_ends_the_game_saying_what_the_camera_saw():
    player = robot.RobotPlayer(policy.Expectimax(), seed=1, agent_name="expectimax")
    move_phone(player.body.world, 0.45, 0.3, 0.0)
    rep = player.play(max_moves=3, progress=False)
    assert rep.moves_applied == 0
    assert rep.failure.startswith("phone not found") and "the camera saw" in rep.failure


class Nudger:
    """An agent that, before move `at`, has the world nudge the phone (the world's side, not the robot's)."""

    def __init__(self, world, inner, at: int, dx_m: float, yaw_deg: float):
        self.world, self.inner, self.at, self.dx, self.yaw = world, inner, at, dx_m, yaw_deg
        self.moves = 0

    def reset(self):
        self.inner.reset()

    def act(self, board):
        self.moves += 1
        if self.moves == self.at:
            move_phone(self.world, self.dx, 0.0, self.yaw)
        return self.inner.act(board)


def test_a_phone_nudged_mid_game_is_found_again_and_the_game_goes_on():
    player = robot.RobotPlayer(policy.Expectimax(), seed=2, agent_name="expectimax")
    player.agent = Nudger(player.body.world, player.agent, at=3, dx_m=0.004, yaw_deg=1.5)
    rep = player.play(max_moves=5, progress=False)
    assert rep.failure is None, rep.failure
    assert rep.relocalizations >= 1 and len(rep.localizations) == 1 + rep.relocalizations
    assert rep.reality["phone"]["relocalized"][-1]["position_error_mm"] < 0.2
    assert rep.misreads_applied == 0 and rep.moves_applied == 5


def test_a_banner_over_the_screen_is_waited_out():
    player = robot.RobotPlayer(policy.Expectimax(), seed=4, agent_name="expectimax")
    world = player.body.world
    render = world.hand_image
    banner = {}

    def hand_image(*args):
        # World side: a banner over the top third of the camera's view of the screen for 1.2 s,
        # from the third move's first picture on.
        image = render(*args)
        if "from" in banner and world.time < banner["from"] + 1.2:
            image = image.copy()
            image[:165] = 240
        return image

    class Banner:
        def __init__(self, inner):
            self.inner, self.moves = inner, 0

        def reset(self):
            self.inner.reset()

        def act(self, board):
            self.moves += 1
            if self.moves == 3:
                banner["from"] = world.time + 3.0  # once the swipe is over
            return self.inner.act(board)

    world.hand_image = hand_image
    player.agent = Banner(player.agent)
    rep = player.play(max_moves=4, progress=False)
    assert rep.failure is None, rep.failure
    assert rep.overlay_waits >= 2 and rep.misreads_applied == 0 and rep.moves_applied == 4


def test_unknown_reality_level_lists_the_levels(capsys):
    with pytest.raises(SystemExit):
        cli.main(["play", "--reality", "sunny"])
    assert "the levels are ideal, nominal, hard" in capsys.readouterr().err


def test_play_json_records_the_reality_and_the_phone_errors(tmp_path):
    out = tmp_path / "game.json"
    assert cli.main(["play", "--agent", "expectimax", "--seed", "6", "--max-moves", "2", "--reality", "nominal",
                     "--reality-seed", "11", "--json", str(out)]) == 0
    rec = json.loads(out.read_text())
    reality = rec["reality"]
    assert reality["level"] == "nominal" and reality["seed"] == 11
    assert reality["phone"]["x_mm"] == Reality.sample("nominal", 11).phone.x_mm  # the drawn values
    for key in ("true_offset_mm", "position_error_mm", "yaw_error_deg", "height_error_mm"):
        assert reality["phone"][key] >= 0
    assert set(reality) >= {"camera", "light", "app"}
    assert rec["localizations"][0]["views"] >= 6


def test_refeeling_the_glass_under_the_board_corrects_an_estimate_off_along_its_normal():
    from baxter2048.policy import make_agent

    player = robot.RobotPlayer(make_agent("random"), seed=0)
    with player.body.world.robot_side():
        player.localize()
        est = player.localizer.estimate
        before = est.board_pose.copy()
        est.board_pose[:3, 3] += 0.0005 * est.board_pose[:3, 2]  # believed 0.5 mm over where it was found
        shift = player.localizer.refeel()
    assert shift == pytest.approx(-0.0005, abs=1e-4)
    assert np.abs(est.board_pose[:3, 3] - before[:3, 3]).max() < 1e-4
    with player.body.world.referee():
        assert not any(t.gesture >= 0 or t.unsafe for t in player.body.world.touches())


def test_one_tap_that_reads_the_glass_high_does_not_move_the_estimate(monkeypatch):
    # The glass where it is believed; the first tap of the refeel reads it 0.7 mm high (as one tap did at
    # `hard`): the estimate stays, where trusting that tap would have lifted every later swipe off the glass.
    import dataclasses

    from baxter2048.policy import make_agent
    from baxter2048.robot import touch

    player = robot.RobotPlayer(make_agent("random"), seed=0)
    feel, calls = touch.feel, []

    def feel_first_high(body, point, normal, settings=None):
        contact = feel(body, point, normal, settings)
        calls.append(contact)
        if len(calls) == 1:
            contact = dataclasses.replace(contact, point=contact.point + 0.0007 * np.asarray(normal))
        return contact

    with player.body.world.robot_side():
        player.localize()
        before = player.localizer.estimate.board_pose.copy()
        monkeypatch.setattr(touch, "feel", feel_first_high)
        shift = player.localizer.refeel()
    assert shift == 0.0 and len(calls) == 3  # felt again, twice, and the two true taps outvote the high one
    assert np.array_equal(player.localizer.estimate.board_pose, before)
