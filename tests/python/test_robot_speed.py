"""The robot's time per move: at most a second of robot time a move at the default settings, the swipe
and the moves within the joints' velocity limits (the URDF's) and acceleration limits (the effort
limits', robot.settings.JOINT_ACCELERATION_LIMITS), the picture taken as soon as the view is steady
and the robot's game still the simulator's."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import control, game, policy, robot, sim
from baxter2048.robot.body import KNOT_S, min_jerk, min_jerk_time
from baxter2048.robot.settings import JOINT_ACCELERATION_LIMITS

VELOCITY_LIMITS = np.array([1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0])  # Rethink's URDF, right arm


def _velocities_and_accelerations(q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    v = np.diff(q, axis=0) / dt
    return v, np.diff(v, axis=0) / dt


@pytest.fixture(scope="module")
def game_on_the_robot():
    player = robot.RobotPlayer(policy.Expectimax(), seed=11, agent_name="expectimax")
    player.prepare()
    rep = player.play(max_moves=12, progress=False)
    return player, rep


def test_a_robot_move_takes_at_most_a_second_of_robot_time(game_on_the_robot):
    _, rep = game_on_the_robot
    assert rep.failure is None, rep.failure
    assert rep.moves_applied == 12
    # A second a move, plus the first look (from where finding the phone left the arm).
    assert rep.sim_s <= 1.0 * rep.moves_applied + 0.6, rep.sim_s / rep.moves_applied


def test_the_robot_game_is_the_simulator_game_move_for_move(game_on_the_robot):
    _, rep = game_on_the_robot
    g, ex = game.Game(11), policy.Expectimax()
    assert rep.misreads_applied == 0 and rep.unsafe_touches == 0
    for m in rep.moves:
        assert np.array_equal(g.board, np.array(m.true_board))
        assert m.read_board == m.true_board
        assert ex.act(g.board) == m.action and m.registered == game.ACTIONS[m.action]
        g.step(m.action)
    assert g.score == rep.score


def test_the_default_swipe_is_short_and_within_the_joint_limits():
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    ctl = control.SwipeController(world)
    for d in control.DIRECTIONS:
        world.set_qpos(sim.VIEWING_Q)
        plan = ctl.plan(d)
        assert plan.duration_s <= 0.75
        q0 = np.asarray(world.qpos)[:7].copy()
        result = ctl.execute(plan, feedback=False)
        assert result.registered_intended, (d, result.gesture)
        q = np.vstack([q0[None], np.asarray(result.qpos)[:, :7]])
        v, a = _velocities_and_accelerations(q, plan.knot_duration)
        assert np.all(np.abs(v).max(axis=0) <= VELOCITY_LIMITS), (d, np.abs(v).max(axis=0))
        assert np.all(np.abs(a).max(axis=0) <= JOINT_ACCELERATION_LIMITS), (d, np.abs(a).max(axis=0))
        # The gesture's drag is well over the game's 10 CSS px (2 screen px each).
        assert np.abs(np.asarray(plan.end_px) - np.asarray(plan.start_px)).max() / 2 > 3 * 10


def test_min_jerk_time_is_the_shortest_move_within_the_limits():
    vmax, amax = VELOCITY_LIMITS, np.asarray(JOINT_ACCELERATION_LIMITS)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q0, q1 = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        t = min_jerk_time(q0, q1, vmax, amax)
        fine = min_jerk(q0, q1, t, knot=t / 2000)
        v, a = _velocities_and_accelerations(np.vstack([q0[None], fine]), t / 2000)
        assert np.all(np.abs(v).max(axis=0) <= vmax * 1.001) and np.all(np.abs(a).max(axis=0) <= amax * 1.01)
        # One knot shorter breaks a limit.
        shorter = t - KNOT_S
        if shorter > 0:
            dq = np.abs(q1 - q0)
            assert np.any(1.875 * dq / shorter > vmax) or np.any(5.7735 * dq / shorter**2 > amax)
    assert min_jerk_time(q0, q0, vmax, amax) == KNOT_S


def _return_knot_by_knot(steady_px_s: float):
    """The robot's return to the viewing pose after an "up" swipe, the arm's joints and whether the view
    was steady recorded knot by knot: (body, knots, steady, start joints, start time, knots moving)."""
    world = sim.World()
    body = robot.Body(world, robot.RobotModel(scene=world.scene), robot.RobotSettings(steady_px_s=steady_px_s))
    ctl = control.SwipeController(world)
    ctl.execute(ctl.plan("up"), feedback=False)
    q0, t0 = np.asarray(world.qpos)[:7].copy(), world.time
    knots, steady = [], []
    follow = world.follow

    def knot_by_knot(ctrl, substeps=6):
        for c in np.atleast_2d(ctrl):
            follow(c[None], substeps)
            knots.append(np.asarray(world.qpos)[:7].copy())
            steady.append(body.steady())
        return []

    world.follow = knot_by_knot
    moving = int(round(body.move_time(np.asarray(world.ctrl)[:7], body.view_q) / KNOT_S))
    body.move_to(body.view_q)
    del world.follow
    return body, knots, steady, q0, t0, moving


def test_the_return_to_the_viewing_pose_is_within_the_limits_and_arrives_steady():
    body, knots, steady, q0, t0, moving = _return_knot_by_knot(robot.RobotSettings().steady_px_s)
    v, a = _velocities_and_accelerations(np.vstack([q0[None], knots]), KNOT_S)
    assert np.all(np.abs(v).max(axis=0) <= VELOCITY_LIMITS), np.abs(v).max(axis=0)
    assert np.all(np.abs(a).max(axis=0) <= JOINT_ACCELERATION_LIMITS), np.abs(a).max(axis=0)
    # The targets lead the path by what the servos need (inverse dynamics): the arm arrives with them.
    assert steady[-1] and len(knots) <= moving + 2, (len(knots), moving)
    assert body.world.time - t0 <= 0.25


def test_the_picture_waits_until_the_view_is_steady_and_no_longer_than_settle_s():
    # A threshold the arm needs a few knots of holding to meet.
    body, knots, steady, _, _, moving = _return_knot_by_knot(2.0)
    assert len(knots) > moving, "it waited"
    assert not any(steady[moving - 1:-1]), "only while the view was not steady"
    assert steady[-1] or len(knots) - moving == round(body.settings.settle_s / KNOT_S)
    qj, qdot = body.joints()
    assert steady[-1] == (body.image_speed(qj, qdot) <= 2.0)
