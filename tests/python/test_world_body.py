"""The true arm, glass and touchscreen of a drawn reality: applied to the true world only (the robot's
model stays the scene's), really different from the model (a plan made on the model tracks worse in
it), seeded (the same seed, the same world), read by the robot only through noisy encoders, and a
touchscreen that reports late, loses and splits touches for the referee to count."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from baxter2048 import control, game, reality, sim, world_body
from test_sim import board_center, solve
from test_world_reality import custom, swipe_left


@pytest.fixture(scope="module")
def ik():
    settings = control.ArmIkSettings()
    settings.position_tolerance, settings.axis_tolerance, settings.posture_weight = 1e-7, 1e-6, 1e-5
    return control.stylus_ik(sim.World(), settings)


def nominal_plan(true: sim.World, direction="left"):
    """(plan, nominal world, start state): the true arm settled at the viewing pose, and a swipe planned
    on a model world (the scene as it is, the phone placed where the true one lies) from the arm's
    measured state."""
    model = sim.World()
    model.set_body_pose("phone", true.body_pose("phone"))
    true.set_qpos(sim.VIEWING_Q)
    true.step(250, ctrl=sim.VIEWING_Q)
    with true.robot_side():
        measured = true.get_state()
    model.set_state({**measured, "time": 0.0})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a plan that stops short of convergence is still a plan
        plan = control.SwipeController(model).plan(direction)
    return plan, model, true.get_state()


def deviation_mm(plan, result) -> float:
    """Largest distance of the tip, at each knot's end, from where the plan predicted it."""
    substeps = len(result.tip) // len(plan.u)
    predicted, tip = np.asarray(plan.predicted_tip), np.asarray(result.tip)[substeps - 1::substeps]
    n = min(len(tip), len(predicted) - 1)
    return 1e3 * float(np.linalg.norm(tip[:n] - predicted[1:n + 1], axis=1).max())


# ------------------------------------------------------------------------ applied where it should be
def test_an_ideal_reality_leaves_the_arm_and_the_touchscreen_the_models():
    r = reality.Reality.sample("ideal", 5)
    assert world_body.body_reality(r) is None and world_body.joint_loop(r) is None
    assert world_body.touch_panel(r) is None
    w, model = sim.World(reality=r), sim.World()
    assert w.core.joint_loop.exact and w.core.touch_panel.exact
    np.testing.assert_array_equal(w.core.servo_gains, model.core.servo_gains)
    assert w.core.stylus_contact == model.core.stylus_contact


def test_the_drawn_body_is_the_true_worlds_and_the_model_stays_the_scenes():
    r = reality.Reality.sample("nominal", 2)
    true, model = sim.World(reality=r), sim.World()
    b, t = r.body, r.touch
    np.testing.assert_allclose(true.core.servo_gains, model.core.servo_gains * b.servo_scale, rtol=1e-12)
    np.testing.assert_array_equal(true.servo_gains, model.servo_gains)  # what the robot is told: the model's
    loop = true.core.joint_loop
    assert (loop.command_hz, loop.latency_s) == (100.0, pytest.approx(b.latency_ms / 1000))
    assert loop.encoder_noise_rad == pytest.approx(b.encoder_noise_mrad / 1000)
    assert loop.backlash_rad == pytest.approx(b.backlash_mrad / 1000)
    panel = true.core.touch_panel
    assert (panel.report_hz, panel.latency_s) == (t.report_hz, pytest.approx(t.latency_ms / 1000))
    assert (panel.jitter_px, panel.down_force_scale, panel.drop_prob) == (1.0, t.down_force_scale, 0.0)
    k0, c0 = model.core.stylus_contact["solref"]
    k, c = true.core.stylus_contact["solref"]
    assert (k, c) == (pytest.approx(k0 * b.tip_stiffness_scale), pytest.approx(c0 * b.tip_damping_scale))
    assert true.core.stylus_contact["friction"] == (b.glass_friction, b.glass_friction)
    assert model.core.joint_loop.exact and model.core.touch_panel.exact
    assert world_body.touch_panel(reality.Reality.sample("hard", 2)).drop_prob == 0.005


# ------------------------------------------------------------------------ really different
def test_a_plan_made_on_the_model_goes_astray_in_the_true_world():
    """The same plan, open loop: in the model world the tip goes where the plan predicted; in the
    nominal reality's true world (its masses, servos, joint loop and backlash) it does not."""
    true = sim.World(reality=reality.Reality.sample("nominal", 0))
    plan, model, start = nominal_plan(true)
    in_model = control.execute(model, plan, feedback=False)
    in_true = control.execute(true, plan, feedback=False)
    # In the model the tip follows the plan to within the distance it covers in one 2 ms step (the
    # tip is sampled at each step's start; the swipe's approach moves it up to ~0.75 m/s).
    assert in_model.registered_intended and deviation_mm(plan, in_model) < 2.0
    assert deviation_mm(plan, in_true) > 5 * deviation_mm(plan, in_model)
    assert in_true.tracking_rms_mm > 20 * in_model.tracking_rms_mm


def test_feedback_takes_up_the_backlash_that_open_loop_leaves():
    true = sim.World(reality=custom(**{"body.backlash_mrad": 1.0}))
    plan, _, start = nominal_plan(true)
    rms = {}
    for feedback in (False, True):
        true.set_state(start)
        rms[feedback] = control.execute(true, plan, feedback=feedback).tracking_rms_mm
    assert rms[False] > 0.05  # 1 mrad of backlash at the shoulder is ~0.1 mm at the tip
    assert rms[True] < 0.5 * rms[False]


# ------------------------------------------------------------------------ seeded
def test_the_same_reality_seed_gives_the_same_world(ik):
    def run(seed):
        w = sim.World(game=game.Game(seed=1), reality=reality.Reality.sample("hard", seed))
        touches = swipe_left(w, ik)
        with w.robot_side():
            encoders = w.qpos
        return w.core.get_state()[1], encoders, [(t.time_down, t.time_up, t.x_up, t.gesture) for t in touches], \
            w.game.board, w.core.servo_gains
    a, b, other = run(7), run(7), run(8)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    assert not np.array_equal(a[0], other[0]) and not np.array_equal(a[4], other[4])


# ------------------------------------------------------------------------ what the robot reads
def test_the_robot_reads_noisy_encoders_and_the_referee_the_truth():
    w = sim.World(reality=custom(**{"body.encoder_noise_mrad": 0.2, "body.command_hz": 100.0}))
    w.set_qpos(sim.VIEWING_Q)
    w.step(10)
    truth = w.qpos
    with w.robot_side():
        q, state = w.qpos, w.get_state()
        np.testing.assert_array_equal(q, w.qpos)  # the same reading until the next step
        np.testing.assert_array_equal(state["qpos"], q)
        np.testing.assert_array_equal(state["ctrl"], w.ctrl)
        error = q - truth
        assert 1e-6 < np.abs(error).max() < 1e-3
        w.step(1)
        assert not np.array_equal(w.qpos - w.core.get_state()[1], error)
        with w.referee():
            np.testing.assert_array_equal(w.qpos, w.core.get_state()[1])


# ------------------------------------------------------------------------ the touchscreen
def test_the_game_moves_when_the_panels_late_report_arrives(ik):
    def lift_time(r):
        w = sim.World(game=game.Game(seed=1), reality=r)
        touches = swipe_left(w, ik, stop_at_lift=True)
        return w.time, touches[0], w.game.moves
    t0, touch0, _ = lift_time(None)
    t1, touch1, moves = lift_time(custom(**{"touch.report_hz": 60.0, "touch.latency_ms": 80.0}))
    assert moves == 1 and touch1.gesture == touch0.gesture
    assert 0.08 <= t1 - t0 <= 0.08 + 1 / 60 + 0.012 + 1e-9  # the latency, a report period, a knot
    assert 0.08 - 0.002 <= touch1.time_up - touch0.time_up <= 0.08 + 1 / 60


def test_lost_and_split_touches_are_counted_for_the_referee(ik):
    lost = sim.World(game=game.Game(seed=1), reality=custom(**{"touch.drop_prob": 1.0}))
    swipe_left(lost, ik)
    assert lost.game.moves == 0 and lost.touches() == []
    assert lost.touch_events() == {"dropped": 1, "split": 0, "fault_dropped": 0}
    assert [t.direction for t in lost.dropped_touches()] == ["left"]
    with lost.robot_side(), pytest.raises(sim.GroundTruthError, match="touch_events"):
        lost.touch_events()
    split = sim.World(game=game.Game(seed=1), reality=custom(**{"touch.split_prob": 1.0, "touch.report_hz": 120.0}))
    touches = swipe_left(split, ik)
    assert len(touches) == 2 and split.touch_events()["split"] == 1
    assert touches[0].time_up < touches[1].time_down


def test_a_scaled_touch_threshold_misses_a_light_press(ik):
    """A steady press whose force is a little above the model's touch-down threshold: the model's
    touchscreen feels it, a panel whose threshold is 1.3 x the model's does not."""
    def press(r, down_force=None):
        w = sim.World(reality=r)
        if down_force is not None:
            w.configure_touchscreen(down_force=down_force, up_force=0.3 * down_force)
        top = w.pixel_to_world(*board_center())
        q = solve(ik, top + [0, 0, 0.002])
        w.set_qpos(q)
        for k in range(1, 161):  # 10 mm/s down to 1.2 mm below the surface: about 1 N
            q = solve(ik, top + [0, 0, 0.002 - 0.0032 * k / 160], q)
            w.step(2, ctrl=q)
        w.step(250)
        return w.touch_samples()[-1, 3], w.touching
    force, _ = press(None)
    assert press(None, 0.85 * force)[1]
    assert not press(custom(**{"touch.down_force_scale": 1.3}), 0.85 * force)[1]
