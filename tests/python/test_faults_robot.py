"""Faults injected mid-game, robot side: each class is noticed from what the robot senses and recovered
from, and the game goes on as the simulator's (but for the app's own second move of a double gesture);
the report accounts per class for what the world injected against what the robot noticed; a game that
cannot go on says which fault and where; the same reality seed gives the same world and game; a
perturbed world really differs from the model the robot plans on."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import control, faults, game, policy, reality, robot, sim
from baxter2048.robot import reading as rules
from baxter2048.robot import touch
from baxter2048.robot.recovery import Notice, RecoverySettings
from baxter2048.robot.referee import fault_accounts, phone_errors
from test_world_body import nominal_plan


class At(faults.FaultPlan):
    """A fault of `fault_class` between moves `at` and `at` + 1, none elsewhere."""

    def __init__(self, fault_class: str, at: int):
        super().__init__(0.0)
        self.fault_class, self.at, self.draws = fault_class, at, 0

    def draw(self):
        self.draws += 1
        return self.fault_class if self.draws == self.at else None


def play(fault_class: str, at: int = 2, moves: int = 4, seed: int = 2, recovery=None, reality_=None):
    player = robot.RobotPlayer(policy.Expectimax(), seed=seed, agent_name="expectimax", reality=reality_,
                               faults=At(fault_class, at), recovery=recovery)
    return player.play(max_moves=moves, progress=False)


def replay_on_the_engine(rep, seed: int) -> list[int]:
    """Checks the robot's game against the engine's, move for move; returns the moves the app applied
    twice (the engine then steps once more to follow)."""
    g, agent, doubled = game.Game(seed), policy.Expectimax(), []
    for i, m in enumerate(rep.moves):
        if not np.array_equal(g.board, np.array(m.true_board)):
            g.step(rep.moves[i - 1].action)  # the previous gesture was applied a second time
            doubled.append(i - 1)
        assert np.array_equal(g.board, np.array(m.true_board)) and agent.act(g.board) == m.action
        g.step(m.action)
    return doubled


@pytest.mark.parametrize("fault_class", faults.FAULT_CLASSES)
def test_each_fault_is_noticed_and_recovered_and_the_game_stays_the_simulators(fault_class):
    rep = play(fault_class)
    assert rep.failure is None, rep.failure
    assert rep.moves_applied == 4 and rep.misreads_applied == 0 and rep.unsafe_touches == 0
    for c in faults.FAULT_CLASSES:
        expected = {"injected": 1, "detected": 1, "recovered": 1} if c == fault_class else \
            {"injected": 0, "detected": 0, "recovered": 0}
        assert rep.faults[c] == {**expected, "unobservable": 0}, c
    assert not any(rep.faults["unmatched"].values())  # in the ideal world nothing else looks like a fault
    (notice,) = rep.fault_notices
    assert notice.move in (2, 3) and notice.recovered
    assert replay_on_the_engine(rep, seed=2) == ([2] if fault_class == "double_gesture" else [])
    assert rep.to_json()["fault_notices"][0]["symptom"] == notice.symptom


def test_a_game_that_cannot_go_on_says_which_fault_and_where_and_is_still_accounted():
    rep = play("frame_lost", recovery=RecoverySettings(max_lost_frames=0))
    assert rep.failure.startswith("move 2 (t = ") and "no frame" in rep.failure and "(frame_lost)" in rep.failure
    assert rep.faults["frame_lost"] == {"injected": 1, "detected": 1, "recovered": 0, "unobservable": 0}
    assert rep.moves_applied == 1 and rep.max_tile > 0  # the referee's columns are there all the same


def test_the_accounts_match_notices_by_symptom_and_time():
    log = [{"class": "swipe_dropped", "time": 1.0, "effect_at": 2.0},
           {"class": "app_freeze", "time": 5.0, "effect_at": 6.0},
           {"class": "double_gesture", "time": 8.0, "effect_at": 9.0, "moved_again": False},
           {"class": "frame_lost", "time": 10.0, "effect_at": None}]
    notices = [Notice("no_change", 1, 1.5, 3.0, recovered=True),   # the lost touch
               Notice("no_change", 2, 6.5, 7.0),                    # after the freeze began: not it
               Notice("no_change", 2, 5.5, 7.0),                    # the freeze, not recovered
               Notice("board_moved", 3, 0.0, 2.5, recovered=True)]  # no nudge came
    acc = fault_accounts(log, notices)
    assert acc["swipe_dropped"] == {"injected": 1, "detected": 1, "recovered": 1, "unobservable": 0}
    assert acc["app_freeze"] == {"injected": 1, "detected": 1, "recovered": 0, "unobservable": 0}
    assert acc["double_gesture"] == {"injected": 1, "detected": 0, "recovered": 0, "unobservable": 1}
    assert acc["frame_lost"] == {"injected": 1, "detected": 0, "recovered": 0, "unobservable": 0}  # still waiting
    assert acc["unmatched"] == {"no_frame": 0, "board_moved": 1, "no_change": 1, "moved_twice": 0, "joint_lag": 0}


def test_a_board_partly_hidden_is_taken_as_unchanged_only_when_no_move_explains_what_is_seen():
    prev = np.array([[2, 0, 0, 0], [0] * 4, [0] * 4, [0] * 4])
    trusted = np.ones((4, 4), dtype=bool)
    trusted[3, 3] = False  # glare over a corner no move of this board can fill alone
    assert rules.unchanged_only(prev, prev.copy(), trusted)
    trusted[0, 3] = False  # now "right (the 2 to a hidden cell), a new 2 where it was" fits as well
    assert not rules.unchanged_only(prev, prev.copy(), trusted)
    board = np.array([[2, 4, 0, 0], [0] * 4, [0] * 4, [0, 0, 0, 2]])
    hidden_top_right = np.ones((4, 4), dtype=bool)
    hidden_top_right[0, 3] = False  # "up, a new 2 where the 2 was" fits
    assert not rules.unchanged_only(board, board.copy(), hidden_top_right)
    assert not rules.unchanged_only(prev, prev.copy(), np.ones((4, 4), dtype=bool))  # nothing hidden: not this rule


def test_the_same_reality_seed_gives_the_same_world_and_the_same_game():
    def run(seed):
        r = reality.Reality.sample("nominal", seed).with_faults(0.6)
        player = robot.RobotPlayer(policy.Expectimax(), seed=1, agent_name="expectimax", reality=r)
        rep = player.play(max_moves=4, progress=False)
        with player.body.world.referee():
            log = player.body.world.fault_log
        return rep, log
    (a, log_a), (b, log_b), (_, log_c) = run(3), run(3), run(4)
    assert a.failure is None and len(log_a) >= 2
    assert log_a == log_b and log_a != log_c
    def moves(rep):  # all but the wall-clock seconds
        return [{k: v for k, v in m.__dict__.items() if k != "solve_s"} for m in rep.moves]
    assert moves(a) == moves(b)
    assert a.faults == b.faults and [n.to_json() for n in a.fault_notices] == [n.to_json() for n in b.fault_notices]
    assert a.reality == b.reality


def test_a_perturbed_world_tracks_the_same_plan_measurably_worse_than_the_ideal_world():
    """A swipe planned on the robot's nominal model, open loop (as the robot swipes), the phone where
    the plan has it: in the ideal world the arm follows the plan's prediction; in a hard world's true
    arm (its masses, servos, joint loop, backlash) it does not, and the stylus strays on the glass."""
    plan, model, _ = nominal_plan(sim.World(reality=reality.Reality.sample("ideal", 0)))
    joints_mrad, contact_mm = {}, {}
    for level in ("ideal", "hard"):
        world = sim.World(reality=reality.Reality.sample(level, 3))
        with world.referee():
            world.set_body_pose("phone", model.body_pose("phone"))
        world.set_qpos(sim.VIEWING_Q)
        world.step(250, ctrl=sim.VIEWING_Q)
        result = control.execute(world, plan, feedback=False)
        assert result.gesture == "left" and not result.unsafe_force
        q, x = np.asarray(result.qpos)[:, :7], np.asarray(plan.x)[1:, :7]
        n = min(len(q), len(x))
        joints_mrad[level] = 1e3 * float(np.abs(q[:n] - x[:n]).max())
        contact_mm[level] = result.tracking_rms_mm
    assert joints_mrad["ideal"] < 0.05 and joints_mrad["hard"] > 5.0
    assert contact_mm["hard"] > 0.5 and contact_mm["hard"] > 20 * contact_mm["ideal"]


def test_a_phone_pushed_to_the_edge_of_reach_is_felt_elsewhere_without_an_unsafe_touch():
    """Nudged away, the phone's usual touch points lie where the arm's IK leaps between postures as the
    stylus descends (the elbow near straight): the robot feels the glass at other points outside the
    board instead, and finds the phone as well as before."""
    world = sim.World(reality=reality.Reality.sample("nominal", 3).with_faults(0.1))
    model = robot.RobotModel(scene=world.scene)
    body = robot.Body(world, model)
    localizer = robot.Localizer(body, model)
    with world.robot_side():
        localizer.locate()
    with world.referee():
        world.inject("phone_nudge")  # 13 mm away from the robot, from the reality's own draws
    with world.robot_side():
        estimate = localizer.locate()
    with world.referee():
        errors = phone_errors(model.geometry.screen(estimate.board_pose), world.screen_frame, model.nominal_screen)
        assert not [t for t in world.touches() if t.unsafe]
    usual = [model.geometry.point(estimate.board_pose, x, y) for x, y in robot.localize.TOUCH_POINTS_PX]
    assert any(not touch.reachable(body, p, estimate.board_pose[:3, 2]) for p in usual)
    assert errors["height_error_mm"] < 0.2 and errors["tilt_error_deg"] < 0.2 and errors["position_error_mm"] < 0.2


def test_a_fault_rate_outside_a_probability_is_refused_by_name():
    with pytest.raises(ValueError, match="1.5"):
        robot.play_game("expectimax", faults=1.5, progress=False)
    with pytest.raises(ValueError, match="'often'"):
        robot.play_game("expectimax", faults="often", progress=False)


def test_the_rules_fill_cells_a_glare_hides_only_when_one_outcome_fits_the_rest():
    from baxter2048.robot.reading import legal_successors, unique_successor

    g = game.Game(5)
    for _ in range(30):
        g.step(int(g.legal_actions()[0]))
    prev = g.board.copy()
    action = int(g.legal_actions()[0])
    g.step(action)
    after = g.board.copy()
    hidden = np.zeros((4, 4), bool)
    hidden[0, 0] = hidden[0, 1] = True  # under the glare, read as anything
    spawn = tuple(np.argwhere(after != legal_successors(prev, action)[0])[0])
    assert not hidden[spawn]
    seen = np.where(hidden, 2048, after)
    np.testing.assert_array_equal(unique_successor(prev, action, seen, ~hidden), after)
    hidden[spawn] = True  # the new tile hidden too: a 2 or a 4 there, or elsewhere -- the rules cannot say
    assert unique_successor(prev, action, seen, ~hidden) is None
    assert unique_successor(prev, action, prev, np.ones((4, 4), bool)) is None  # the board did not change


def test_a_joint_lag_is_judged_against_moves_that_move_each_joint_alike_and_a_few_stalls_do_not_raise_the_bar():
    # Two kinds of move in about the same direction (cosine 0.99): B turns joint 3 twice as far as A
    # and misses there by 3 % of the move where A misses by 1 %. A B move's miss is no lag; an A move
    # missing like a B move is one. Two stalled A moves (joint 0 off by 15 %) leave A's bar as it was.
    from baxter2048.robot.recovery import Recovery

    rec = Recovery(body=None)
    d = np.zeros(7)
    d[0] = 1.0
    a_motion = np.array([0.20, 0, 0, 0.03, 0, 0, 0])
    b_motion = np.array([0.20, 0, 0, 0.065, 0, 0, 0])
    for k in range(10):
        ratio_a = np.full(7, 0.01) + 0.001 * (k % 3)
        if k in (3, 7):
            ratio_a[0] = 0.15  # stalled
        ratio_b = np.full(7, 0.01) + 0.001 * (k % 3)
        ratio_b[3] = 0.03 + 0.001 * (k % 3)
        rec._lag_moves.append((d, a_motion, ratio_a))
        rec._lag_moves.append((b_motion / np.linalg.norm(b_motion), b_motion, ratio_b))
    frac_a = rec._lag_fraction(d, a_motion, 0.20)
    frac_b = rec._lag_fraction(b_motion / np.linalg.norm(b_motion), b_motion, 0.20)
    assert frac_b[3] > 0.032  # B's own misses are within its bar
    assert frac_a[3] < 0.03  # A missing as B does is a lag
    assert frac_a[0] < 0.05  # the stalls did not raise A's bar: the next stall (0.15) is seen
    # A move of a kind not seen yet gets the first bar.
    unseen = rec._lag_fraction(d, np.array([0.2, 0.1, 0, 0, 0, 0, 0]), 0.2)
    assert np.allclose(unseen, RecoverySettings().lag_first_per_rad)


def test_a_joint_lag_on_a_move_watched_before_is_judged_against_that_moves_own_misses():
    # `hard` game 4,000,004: back to the view after a right swipe, joint 0 turns 7 mrad of a 200 mrad
    # move and misses the model by 0.3-0.7 mrad each time (the other joints by up to 20 mrad, alike
    # each time); stalled for 0.1-0.25 s, it missed by 1.2-2.0 mrad - under the bar of moves alike
    # (1.5 mrad and a share of the move's size), unnoticed, 4 stalls of 4. Against the same move's own
    # misses, knot by knot, the stall shows; a miss like the earlier ones does not, nor a joint that
    # leads its prediction (a stall only holds a joint back), nor one of the few moves that start at
    # another phase of the joint loop.
    from baxter2048.robot.recovery import Recovery

    rng = np.random.default_rng(0)
    rec = Recovery(body=None)
    start = np.zeros(7)
    target = np.array([0.007, -0.149, 0.119, 0.031, 0.103, 0.199, 0.0004])
    knots = 26
    s = np.linspace(0.0, 1.0, knots)[:, None]
    progress = 10 * s**3 - 15 * s**4 + 6 * s**5
    model_miss = np.array([0.0005, 0.015, 0.014, 0.0045, 0.012, 0.02, 0.0004]) * np.sin(np.pi * s) * np.sign(target)

    def move(sd=0.0001):
        return model_miss + rng.normal(0.0, sd, (knots, 7))

    def record(error):
        starts, errors = rec._lag_traces.setdefault(rec._target_key(target), ([], []))
        starts.append(start + rng.normal(0, 0.0005, 7))
        errors.append(error)
    for _ in range(RecoverySettings().lag_same_min - 1):
        record(move())
    assert rec._lag_beyond_same(start, target, move()) is None  # not watched often enough yet
    shift = np.zeros((knots, 7))  # a move that starts at another phase of the 100 Hz joint loop: the
    shift[1:, 5] = np.diff(model_miss[:, 5])  # fast wrist's misses a few mrad off, now and then
    for k in range(20):
        record(move() + (shift if k % 5 == 2 else 0.0))
    assert rec._lag_beyond_same(start, target, move()).max() < 0
    assert 1e3 * np.abs(shift).max() > 1.5 and rec._lag_beyond_same(start, target, move() + shift).max() < 0
    stalled = move()
    held = s[:, 0] < 0.35  # joint 0 held for the first 0.1 s of the move, then it catches up
    stalled[held, 0] -= target[0] * progress[held, 0]
    stalled[~held, 0] -= target[0] * progress[held, 0][-1] * np.exp(-(s[~held, 0] - 0.35) / 0.1)
    assert 1e3 * np.abs(stalled[:, 0]).max() < 2.5  # a miss the rule of moves alike lets pass
    excess = rec._lag_beyond_same(start, target, stalled)
    assert int(np.argmax(excess)) == 0 and excess[0] > 0
    ahead = move()
    ahead[:, 0] += target[0] * progress[:, 0] * np.sin(np.pi * s[:, 0])
    assert rec._lag_beyond_same(start, target, ahead)[0] < 0


def test_a_joint_held_on_a_move_that_turns_it_about_1_mrad_is_seen_from_what_it_took_back_of_its_motion():
    # `hard` game 4,000,027 at t = 824.15 s: back to the view, joint 0's command swings 2-5 mrad only to
    # counter the other joints, the joint itself turns about 1 mrad; the encoders' noise is 0.175 mrad.
    # Stalled for the whole move (0.17 s), it stayed where it was: a miss of about its motion, under 2x
    # the same move's own spread (the knots early in the move, where the start's noise shows), unseen.
    # What the misses take back of the joint's motion (about all of it) shows it; the same move's own
    # misses do not, nor a joint whose motion is within its noise (the last, 0.1 mrad).
    from baxter2048.robot.recovery import Recovery

    rng = np.random.default_rng(1)
    rec = Recovery(body=None)
    start = np.zeros(7)
    target = np.array([-0.001, -0.129, 0.114, 0.052, 0.033, 0.197, 0.0001])
    knots = 15
    u = np.linspace(0.0, 1.0, knots)[:, None]
    motion = target * (10 * u**3 - 15 * u**4 + 6 * u**5)
    model_miss = np.array([0.0001, 0.011, 0.009, 0.004, 0.004, 0.02, 0.0]) * np.sin(np.pi * u) * np.sign(target)

    def move():  # each reading's noise, and the start's, which the model's prediction starts from
        return model_miss + rng.normal(0.0, 0.000175, (knots, 7)) + np.where(u < 0.3, 1, 0.3) * rng.normal(0, 0.0003, 7)

    key = rec._target_key(target)
    for _ in range(30):
        starts, errors = rec._lag_traces.setdefault(key, ([], []))
        starts.append(start + rng.normal(0, 0.0005, 7))
        errors.append(move())
        rec._lag_motions.setdefault(key, []).append(motion + rng.normal(0, 0.00005, (knots, 7)))
    stalled = move()
    stalled[:, 0] -= motion[:, 0]  # held where it was for the whole move
    assert rec._lag_beyond_same(start, target, stalled).max() < 0  # under the same move's own spread
    held = rec._held_same(start, target, stalled, motion)
    assert int(np.argmax(held)) == 0 and held[0] > 0
    for _ in range(30):
        assert rec._held_same(start, target, move(), motion).max() < 0
    tiny = move()
    tiny[:, 6] -= motion[:, 6]
    assert rec._held_same(start, target, tiny, motion)[6] == -np.inf


def test_a_direction_pressed_deeper_is_planned_that_much_lower_into_the_glass_up_to_its_limit():
    # A swipe the board ignored with the glass where it is believed: that direction's plans aim
    # retry_press_step_m deeper from then on (the true arm stopped short), at most retry_press_max_m;
    # the other directions and a phone placed anew are as before.
    from baxter2048.robot.player import RobotPlayer

    player = RobotPlayer(policy.make_agent("random"), seed=0)
    body, s = player.body, player.settings
    normal = np.asarray(body.model.screen.normal)
    centre = np.asarray(body.model.screen.center)

    def deepest(action):
        plan, _ = body.plan(action)
        return float(((np.asarray(plan.reference_tip) - centre) @ normal).min())

    up, left = deepest(0), deepest(3)
    assert body.press_deeper(0, s.retry_press_step_m, s.retry_press_max_m) == pytest.approx(s.retry_press_step_m)
    assert deepest(0) == pytest.approx(up - s.retry_press_step_m, abs=2e-5)
    assert deepest(3) == pytest.approx(left, abs=1e-9)  # the cached plan of another direction stands
    for _ in range(3):
        body.press_deeper(0, s.retry_press_step_m, s.retry_press_max_m)
    assert deepest(0) == pytest.approx(up - s.retry_press_max_m, abs=2e-5)
    body.phone_placed()
    assert deepest(0) == pytest.approx(up, abs=2e-5)


def test_a_reading_whose_hidden_cells_could_hold_the_gesture_applied_twice_is_not_taken_for_one_move():
    # `hard` game 4,000,003, move 120: the panel split a left swipe, the app moved left twice, and a
    # glare patch hid the cell the second slide had moved the first new tile to. What the camera read
    # confidently is also one left move with its new tile: taken for that, the robot played on a board
    # one tile short. It must look again until the hidden cells decide.
    from baxter2048.robot.player import RobotPlayer
    from baxter2048.robot.settings import RobotFailure
    from baxter2048.vision import BoardReading

    prev = np.array([[0, 2, 0, 0], [0, 0, 4, 0], [0, 2, 8, 2], [16, 32, 64, 128]])
    seen = np.array([[2, 0, 0, 0], [4, 0, 0, 0], [2, 8, 2, 2], [16, 32, 64, 128]])  # the truth: (1, 1) is a 2
    hidden = np.zeros((4, 4), bool)
    hidden[1, 1] = hidden[1, 2] = hidden[2, 1] = True
    left = game.ACTIONS.index("left")
    assert rules.is_successor(prev, left, seen)  # one left and a new 2 ...
    truth = seen.copy()
    truth[1, 1] = 2
    assert rules.repeated_successor(prev, left, truth) == 2  # ... and two, with the second's tile hidden
    reading = BoardReading(True, seen, np.where(hidden, 0.2, 0.99).astype(np.float32), np.zeros((4, 2), np.float32))
    player = RobotPlayer(policy.make_agent("random"), seed=0)
    looks = []
    player._look_settled = lambda: (looks.append(1), (reading, 1))[1]
    player.view = lambda q=None: None
    player.body.hold = lambda seconds: None
    player._recapture_q = lambda away, orbits: None
    player.exposure.update = lambda image, r: False
    player._check_place = lambda r: None
    with pytest.raises(RobotFailure, match="tell apart outcomes"):
        player._read_confident(prev, left)
    assert len(looks) == player.settings.max_captures
    # ... and with the hidden cells read, the same board is taken at once.
    reading = BoardReading(True, seen, np.full((4, 4), 0.99, np.float32), np.zeros((4, 2), np.float32))
    looks.clear()
    assert np.array_equal(player._read_confident(prev, left)[0].values, seen) and len(looks) == 1


def test_a_move_that_ends_the_game_only_applied_twice_is_taken_for_the_end_and_its_double_noticed():
    # `hard` game 4,000,009 at 5453fa0, move 508: the app applied the gesture twice (a double gesture)
    # and the second slide's new tile left no legal move; the game-over overlay washed the tiles out,
    # and as the move applied once could not end the game, the robot failed ("no usable reading").
    from types import SimpleNamespace

    from baxter2048.robot.player import RobotPlayer, can_end
    from baxter2048.robot.settings import RobotFailure

    board = np.array([[256, 16, 2, 256], [512, 16, 512, 32], [8, 32, 32, 8], [64, 256, 256, 2]])
    up = game.ACTIONS.index("up")
    assert rules.terminal_successors(board, up)[0] == 0 and can_end(board, up)
    assert not can_end(board, up, repeats=1) and not can_end(np.array([[2, 0, 0, 0]] + [[0] * 4] * 3), up)
    player = RobotPlayer(policy.make_agent("random"), seed=0)
    player.swipe = lambda action, fresh=False: (SimpleNamespace(gesture="up", peak_force_n=1.0), 0.0)

    def unreadable(prev, action):
        raise RobotFailure("move 1: no usable reading after 6 captures")
    player.read_confident = unreadable
    player.referee.between_moves = lambda: None
    player.referee.end_move = lambda *args: None
    player.referee.inferred_game_over = lambda: None
    assert player._move(board, up) is None and player.report.ended.startswith("game over (inferred")
    # ... and the double is noticed: only two applications of the move can have ended the game.
    assert player.report.repeated_gestures == 1
    assert [n.symptom for n in player.recovery.notices] == ["moved_twice"]


def test_a_localization_that_fails_after_the_board_moved_is_tried_again_before_reading():
    # `hard` game 4,000,017 (faults 0.05), move 455: the phone nudged, the new fit 1.1 degrees off, and
    # its touch felt no glass 2.4 mm under where it put it: the game failed. The next localization, from
    # where the arm was then, found it; no reading is taken against an estimate that is not there.
    from baxter2048.robot import player as player_mod
    from baxter2048.robot.settings import RobotFailure

    player = player_mod.RobotPlayer(policy.make_agent("random"), seed=0)
    calls = []

    def read(prev, action):
        calls.append("read")
        if calls.count("read") == 1:
            raise player_mod._Relocalize()
        return "the reading", 1

    def localize():
        calls.append("localize")
        if calls.count("localize") == 1:
            raise RobotFailure("touch at (693.4, -492.4, -187.9) mm: no contact felt down to 4.0 mm below")
    player._read_confident, player.localize = read, localize
    assert player.read_confident() == ("the reading", 1)
    assert calls == ["read", "localize", "localize", "read"] and player.report.relocalizations == 2
    assert [(n.symptom, n.recovered) for n in player.recovery.notices] == [("board_moved", True)]
    # Every localization failing: a failure that says so, and why the last one did.
    player.localize = lambda: (_ for _ in ()).throw(RobotFailure("no contact felt"))
    calls.clear()
    with pytest.raises(RobotFailure, match="after 3 localizations.*the last failed: no contact felt"):
        player.read_confident()
