"""Faults injected mid-game, world side: each class has its effect on the world (the phone nudged, a
swipe lost, a gesture applied twice, a frame lost, the app frozen, a joint stalled), injected and
effective faults are counted for the referee, the plan draws at its rate from the reality's stream
(the same seed, the same faults), and bad classes and rates are refused by name."""

from __future__ import annotations

import math

import numpy as np
import pytest
from baxter2048 import faults, game, reality, sim
from test_world_reality import ik, swipe_left  # noqa: F401  (ik: the fixture)

# An ideal world with faults on top: the faults take the nominal figures.
FAULTY = reality.Reality.sample("ideal", 0).with_faults(0.1)


def counts(world, fault_class):
    return world.fault_counts()[fault_class]


# ------------------------------------------------------------------------ names, rates, plans
def test_the_fault_classes_and_bad_input_are_named():
    assert sim.FAULT_CLASSES == ("phone_nudge", "swipe_dropped", "double_gesture", "frame_lost", "app_freeze",
                                 "joint_stall")
    with pytest.raises(ValueError, match="'nudge'.*phone_nudge"):
        sim.FaultPlan(0.1, ["phone_nudge", "nudge"])
    with pytest.raises(ValueError, match="1.5"):
        sim.FaultPlan(1.5)
    with pytest.raises(ValueError, match="-0.1"):
        reality.Reality.sample("hard", 0).with_faults(-0.1)
    with pytest.raises(ValueError, match="'lots'"):
        reality.Reality.sample("hard", 0).with_faults("lots")
    with pytest.raises(ValueError, match="'lost_frame'"):
        sim.World().inject("lost_frame")


def test_a_plan_draws_its_rate_from_the_realitys_stream():
    r = reality.Reality.sample("hard", 4).with_faults(0.25)
    assert r.to_json()["faults"]["rate"] == 0.25 and r.body == reality.Reality.sample("hard", 4).body
    draws = [sim.FaultPlan.for_reality(r) for _ in range(2)]
    a, b = ([p.draw() for _ in range(6000)] for p in draws)
    assert a == b  # the same reality, the same plan
    injected = [c for c in a if c is not None]
    assert len(injected) / len(a) == pytest.approx(0.25, abs=0.02)
    for c in sim.FAULT_CLASSES:
        assert injected.count(c) / len(injected) == pytest.approx(1 / 6, abs=0.03)
    only = sim.FaultPlan.for_reality(r, classes=("frame_lost",))
    assert {only.draw() for _ in range(200)} == {None, "frame_lost"}
    assert {sim.FaultPlan(0.0).draw() for _ in range(100)} == {None}


def test_between_moves_injects_counts_and_tells_the_robot_nothing():
    w = sim.World(faults=sim.FaultPlan(1.0, ("frame_lost",)))
    assert w.between_moves() == "frame_lost"
    with w.robot_side():
        assert w.between_moves() is None  # injected all the same
        assert w.inject("frame_lost") is None
        with pytest.raises(sim.GroundTruthError, match="fault_counts"):
            w.fault_counts()
        with pytest.raises(sim.GroundTruthError, match="fault_log"):
            _ = w.fault_log
    assert counts(w, "frame_lost") == {"injected": 3, "took_effect": 0}
    assert sim.World(reality=FAULTY).fault_counts()["phone_nudge"] == {"injected": 0, "took_effect": 0}


def test_the_same_seed_gives_the_same_faults():
    def run(seed):
        w = sim.World(reality=reality.Reality.sample("nominal", seed).with_faults(0.5),
                      faults=sim.FaultPlan.for_reality(reality.Reality.sample("nominal", seed).with_faults(0.5),
                                                       classes=("phone_nudge", "app_freeze", "joint_stall")))
        for _ in range(20):
            w.between_moves()
        return w.fault_log, w.body_pose("phone")
    (log_a, pose_a), (log_b, pose_b), (log_c, _) = run(3), run(3), run(4)
    assert log_a == log_b and len(log_a) > 3
    np.testing.assert_array_equal(pose_a, pose_b)
    assert log_a != log_c


# ------------------------------------------------------------------------ each class, its effect
def test_a_nudge_moves_the_phone_along_the_table_within_its_leash():
    w = sim.World(reality=FAULTY)
    f0 = w.screen_frame
    entry = w.inject("phone_nudge")
    f1 = w.screen_frame
    moved = 1000 * np.linalg.norm(f1.center[:2] - f0.center[:2])
    assert 5 <= moved <= 20 + 1e-9 and math.hypot(entry["dx_mm"], entry["dy_mm"]) == pytest.approx(moved)
    assert f1.center[2] == pytest.approx(f0.center[2], abs=1e-12)
    turn = math.degrees(math.atan2(f0.right[0] * f1.right[1] - f0.right[1] * f1.right[0], f0.right @ f1.right))
    assert turn == pytest.approx(entry["yaw_deg"], abs=1e-9) and abs(turn) <= 3
    for _ in range(60):
        w.inject("phone_nudge")
        assert 1000 * np.linalg.norm(w.screen_frame.center[:2] - f0.center[:2]) <= 30 + 1e-9
    assert counts(w, "phone_nudge") == {"injected": 61, "took_effect": 61}


def test_a_dropped_swipe_never_reaches_the_game(ik):  # noqa: F811
    w = sim.World(game=game.Game(seed=1), reality=FAULTY)
    w.inject("swipe_dropped")
    assert swipe_left(w, ik) == [] and w.game.moves == 0
    assert w.touch_events()["fault_dropped"] == 1 and [t.direction for t in w.dropped_touches()] == ["left"]
    assert counts(w, "swipe_dropped") == {"injected": 1, "took_effect": 1}
    assert w.fault_log[0]["effect_at"] == w.dropped_touches()[0].time_up
    swipe_left(w, ik)  # the next one goes through
    assert w.game.moves == 1


def test_a_double_gesture_moves_the_game_twice(ik):  # noqa: F811
    board = np.array([[2, 2, 4, 8], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    w = sim.World(game=game.Game.from_board(board, seed=1), reality=FAULTY)
    w.inject("double_gesture")
    (touch,) = swipe_left(w, ik)
    twice = game.Game.from_board(board, seed=1)
    twice.step("left")
    twice.step("left")
    assert w.game.moves == 2 and np.array_equal(w.game.board, twice.board) and w.game.score == twice.score
    assert [m[:2] for m in w.moves] == [(touch.index, touch.gesture)] * 2
    assert counts(w, "double_gesture") == {"injected": 1, "took_effect": 1}
    assert w.fault_log[0]["moved_again"] and w.fault_log[0]["looks_once"] is False  # two moves, as seen
    swipe_left(w, ik)
    assert w.game.moves == 3  # once again


def test_a_double_gesture_that_leaves_a_board_one_move_gives_leaves_no_trace():
    # `hard` game 4,000,024 (faults 0.05): the app applied a gesture twice and the board it left is one
    # that a single move gives (a slide and one new tile): no picture tells it from a single move.
    once = np.array([[4, 0, 2, 0], [8, 2, 0, 0], [64, 8, 4, 2], [256, 32, 16, 8]]), \
        np.array([[4, 2, 0, 0], [8, 2, 4, 0], [64, 8, 4, 2], [256, 32, 16, 8]])
    seen = np.array([[4, 0, 0, 0], [2, 0, 0, 0], [16, 4, 0, 0], [64, 128, 8, 2]]), \
        np.array([[2, 0, 0, 4], [0, 0, 0, 4], [0, 0, 16, 4], [64, 128, 8, 2]])
    assert faults.looks_once(*once) and not faults.looks_once(*seen)
    entry = {"class": "double_gesture", "effect_at": 426.525, "moved_again": True}
    assert faults.unobservable({**entry, "looks_once": True})
    assert not faults.unobservable({**entry, "looks_once": False})
    assert faults.unobservable({**entry, "moved_again": False})


def test_a_lost_frame_raises_once():
    w = sim.World(reality=FAULTY)
    w.set_qpos(sim.VIEWING_Q)
    before = w.hand_image()
    w.inject("frame_lost")
    with w.robot_side(), pytest.raises(sim.FrameLost, match="no frame"):
        w.hand_image()
    assert np.array_equal(w.hand_image(), before)
    assert counts(w, "frame_lost") == {"injected": 1, "took_effect": 1}
    assert issubclass(sim.FrameLost, RuntimeError) and sim.FrameLost is faults.FrameLost


def test_a_frozen_app_ignores_the_gesture_and_keeps_its_picture(ik):  # noqa: F811
    w = sim.World(game=game.Game(seed=1), reality=FAULTY)
    entry = w.inject("app_freeze")
    assert 0.3 <= entry["duration_s"] <= 1.0
    (touch,) = swipe_left(w, ik, stop_at_lift=True)
    assert w.game.moves == 0 and w.moves == []
    (log,) = w.fault_log
    assert log["effect_at"] == touch.time_up and log["ignored_gestures"] == 1
    assert w._app.frozen(w.time)  # its picture stays (test_app's frozen app)
    w.step(int(round(entry["duration_s"] / sim.TIMESTEP)) + 1)
    assert not w._app.frozen(w.time)
    swipe_left(w, ik)  # thawed: the next swipe moves the game
    assert w.game.moves == 1


def test_a_stalled_joint_lags_its_command():
    def move(world, inject):
        world.set_qpos(sim.VIEWING_Q)
        if inject:
            world.inject("joint_stall")
        target = sim.VIEWING_Q + np.array([0.0, -0.15, 0.0, 0.0, 0.0, 0.0, 0.0])
        s = np.linspace(0, 1, 25)[:, None]
        lag = 0.0
        for u in sim.VIEWING_Q + (target - sim.VIEWING_Q) * (3 * s**2 - 2 * s**3):  # 0.3 s
            world.step(6, ctrl=u)
            lag = max(lag, abs(world.core.get_state()[1][1] - u[1]))
        return lag
    stalled, free = sim.World(reality=FAULTY), sim.World(reality=FAULTY)
    lag, free_lag = move(stalled, True), move(free, False)
    (log,) = stalled.fault_log
    assert log["joint"] == 1 and 0 < log["effect_at"] < 0.05  # once the command has moved 1 mrad
    assert 0.1 <= log["duration_s"] <= 0.3 and log["torque_fraction"] == 0.0
    assert lag > free_lag + 0.03  # held while its command went on
    assert counts(stalled, "joint_stall") == {"injected": 1, "took_effect": 1}
    assert counts(free, "joint_stall") == {"injected": 0, "took_effect": 0}


class _Panel:
    """The C++ world's touch log as the faults see it: a touch lifts and is lost (a drop pending) or logged."""

    screen_frame = type("Frame", (), {"center": np.zeros(3)})()
    stalls: list = []
    stalls_pending = 0
    time = 0.0

    def __init__(self):
        self.log, self.lost, self.drops_pending = [], [], 0

    touch_count = property(lambda self: len(self.log))

    def drop_next_swipe(self, n):
        self.drops_pending += n

    def dropped_touches(self):
        return list(self.lost)

    def touches(self, start=0):
        return self.log[start:]

    def touch(self, down, up, gesture):
        t = type("Touch", (), {"time_down": down, "time_up": up, "gesture": gesture})()
        if self.drops_pending:
            self.drops_pending -= 1
            self.lost.append(t)
        else:
            self.log.append(t)
        return t


class _App:
    def __init__(self):
        self.until = -1.0

    def freeze(self, start, end):
        self.until = end

    def frozen(self, time):
        return time < self.until


def test_a_lost_swipe_whose_stroke_touched_again_with_the_same_gesture_leaves_no_trace():
    # `hard` game 4,000,012 near t = 41.2 s: the stylus bounced on a left swipe (two touches 30 ms
    # apart, both left); the fault lost the first, the app applied the second: the game moved once, as
    # the swipe asked - nothing the robot senses differs from a swipe without the fault.
    from baxter2048.robot.referee import fault_accounts

    left, down = game.ACTIONS.index("left"), game.ACTIONS.index("down")

    def lost_then(gap_s, gesture, frozen=False):
        panel = _Panel()
        wf = faults.WorldFaults(panel, _App())
        wf.inject("swipe_dropped")
        if frozen:
            wf.inject("app_freeze")  # the app hangs at the next gesture it receives
        panel.touch(41.086, 41.198, left)
        after = panel.touch(41.198 + gap_s, 41.198 + gap_s + 0.07, gesture)
        wf.sync()
        entry = wf.log[0]
        assert entry["effect_at"] == 41.198
        if gap_s < faults.SAME_STROKE_S and gesture == left:
            assert "same_stroke" not in entry  # undecided until the app had the next touch
        wf.on_gesture(after.time_up)
        wf.sync()
        return entry
    bounced = lost_then(0.03, left)
    assert bounced["same_stroke"] and faults.unobservable(bounced)
    assert fault_accounts([bounced], [])["swipe_dropped"] == {"injected": 1, "detected": 0, "recovered": 0,
                                                             "unobservable": 1}
    # The robot's next swipe (a view and a picture later), another gesture, or a frozen app that
    # ignored the second touch: the lost swipe shows (the board did not change).
    for entry in (lost_then(0.8, left), lost_then(0.03, down), lost_then(0.03, left, frozen=True)):
        assert entry["same_stroke"] is False and not faults.unobservable(entry)
    assert not faults.unobservable({"class": "joint_stall", "effect_at": 1.0})
