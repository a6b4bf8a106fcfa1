"""The iLQR swipe controller from Python: a planned swipe registers its direction in the world and
moves the game, the plan's arrays are consistent and finite, bad input and an unreachable phone give
clear errors, a warm re-solve starts where the cold one ended, settings are the C++ structs set by
name, the planner plans on the screen frame it is given, and the arm's IK poses the stylus and the
camera."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import control, game, sim, swipes


@pytest.fixture(scope="module")
def left_swipe():
    world = sim.World(game=game.Game(seed=3))
    world.set_qpos(sim.VIEWING_Q)
    board_before = world.game.board.copy()
    ctl = control.SwipeController(world, max_iterations=6)
    plan = ctl.plan("left")
    result = ctl.execute(plan)
    return world, ctl, plan, result, board_before


def test_swipe_registers_and_moves_the_game(left_swipe):
    world, _, plan, result, board_before = left_swipe
    assert result.registered_intended, (result.gesture, result.touches)
    assert result.gesture == "left"
    assert 0.1 < result.peak_force_n < 5.0
    assert not result.unsafe_force and result.error == ""
    assert result.other_contact_steps == 0
    assert result.tracking_rms_mm < 0.5 and result.tracking_max_mm < 2.0
    # The gesture reached the game through the world's touchscreen log.
    assert world.moves and world.moves[-1][1] == 3
    expected, _ = game.slide(board_before, 3)
    if world.moves[-1][2]:  # moved: the board is the slide plus one spawned tile
        diff = world.game.board != expected
        assert diff.sum() == 1 and expected[diff][0] == 0
    else:
        assert np.array_equal(world.game.board, board_before)


def test_plan_arrays_are_consistent(left_swipe):
    _, ctl, plan, result, _ = left_swipe
    N = ctl.settings.task.horizon
    assert N < 100, "the default swipe is short"
    assert plan.x.shape == (N + 1, 21) and plan.u.shape == (N, 7) and plan.K.shape == (N, 7, 21)
    for a in (plan.x, plan.u, plan.K, plan.predicted_tip, plan.reference_tip):
        assert np.isfinite(a).all()
    assert plan.polyline.shape == (5, 3)
    assert [w[0] for w in plan.waypoints] == ["hover above start", "touch start", "midway", "touch end", "lift off"]
    assert np.all(np.diff(plan.cost) <= 0), "accepted iterations never increase the cost"
    assert plan.iterations >= 1 and len(plan.mu) == plan.iterations
    assert set(plan.timings) >= {"linearize_s", "backward_s", "forward_s", "solve_s"}
    assert abs(plan.knot_duration - 0.012) < 1e-12
    assert abs(plan.duration_s - N * 0.012) < 1e-12
    assert abs(ctl.settings.task.duration_s() - plan.duration_s) < 1e-12
    # The nominal's state carries q_target: x[t+1] targets = x[t] targets + u[t] (within the ranges).
    assert np.allclose(plan.x[1:, 14:], plan.x[:-1, 14:] + plan.u, atol=1e-12)
    # The executed path: 6 physics steps a knot.
    assert result.tip.shape == (6 * N, 3) and result.force.shape == (6 * N,)
    assert len(result.touch_points()) == result.contact_steps


def test_warm_resolve_starts_at_the_cold_optimum(left_swipe):
    world, ctl, plan, _, _ = left_swipe
    world.set_qpos(sim.VIEWING_Q)
    again = ctl.replan(plan)
    assert again.cost[0] <= plan.cost[0]
    assert again.cost[-1] <= 1.05 * plan.cost[-1] + 1e-9


def test_contact_gate_changes_nothing_but_the_time():
    """The same plan, bit for bit, with collision detection skipped where no contact can arise, and
    derivative skip and unknown iLQR settings pass through by name."""
    plans = []
    for gate in (True, False):
        world = sim.World(game=game.Game(seed=3))
        world.set_qpos(sim.VIEWING_Q)
        ctl = control.SwipeController(world, max_iterations=3, gate_contacts=gate)
        plans.append(ctl.plan("up"))
    assert np.array_equal(plans[0].x, plans[1].x) and np.array_equal(plans[0].u, plans[1].u)
    # Derivative skip interpolates part of the knots (the short swipe's contact changes are a larger
    # share of its knots, each differentiated).
    assert plans[0].timings["interpolated_knots"] > 0.25 * plans[0].timings["linearized_knots"]
    world = sim.World(game=game.Game(seed=3))
    world.set_qpos(sim.VIEWING_Q)
    exact = control.SwipeController(world, max_iterations=3, ilqr={"derivative_skip": 1}).plan("up")
    assert exact.timings["interpolated_knots"] == 0
    with pytest.raises(ValueError, match="unknown iLQR setting"):
        control.SwipeController(world, ilqr={"derivative_skipping": 2})


def test_the_result_is_a_view_of_the_execution_in_report_units(left_swipe):
    _, _, _, result, _ = left_swipe
    e = result.execution
    assert isinstance(e, control.SwipeExecution)
    assert result.peak_force_n == e.peak_force and result.tracking_rms_mm == 1e3 * e.tracking_rms_m
    assert result.gesture == game.direction_name(e.gesture) and result.direction == "left"
    assert [t.index for t in result.touches] == list(range(len(result.touches)))


def test_settings_are_the_cpp_structs_set_by_name():
    s = control.planner_settings(threads=1, ilqr={"mu_min": 2.0, "finite_difference.epsilon": 1e-7})
    assert isinstance(s, control.SwipePlannerSettings)
    assert s.ilqr.threads == 1 and s.ilqr.mu_min == 2.0 and s.ilqr.finite_difference.epsilon == 1e-7
    assert s.ilqr.max_iterations == 15, "the planner's own defaults, not IlqrSettings()'s"
    assert control.IlqrSettings().max_iterations == 100
    assert {"derivative_skip", "line_search_steps", "threads"} <= set(control.fields(s.ilqr))
    with pytest.raises(ValueError, match="unknown iLQR setting 'mu'"):
        control.planner_settings(ilqr={"mu": 1.0})
    with pytest.raises(ValueError, match="derivative_skip"):
        control.planner_settings(ilqr={"derivative_skip": 1.5})
    world = sim.World()
    ctl = control.SwipeController(world, settings=s)
    assert ctl.settings.ilqr.mu_min == 2.0
    assert ctl.settings.touchscreen.down_force == control.SwipePlannerSettings().touchscreen.down_force


@pytest.mark.filterwarnings("ignore:swipe up. iLQR stopped:RuntimeWarning")
def test_the_planner_plans_on_the_screen_frame_it_is_given():
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    ctl = control.SwipeController(world, max_iterations=0)
    truth = world.screen_frame
    assert ctl.screen is None
    on_truth = ctl.plan("up")
    estimate = world.screen_frame
    estimate.center = truth.center + 0.003 * truth.right  # the robot believes the phone 3 mm to its right
    ctl.screen = estimate
    on_estimate = ctl.plan("up")
    assert np.array_equal(on_estimate.screen.center, estimate.center) and ctl.screen is not None
    assert np.allclose(on_estimate.polyline - on_truth.polyline, 0.003 * truth.right, atol=1e-12)
    ctl.screen = None
    assert np.array_equal(ctl.plan("up").polyline, on_truth.polyline)


def test_the_arm_ik_poses_the_stylus_and_the_camera():
    world = sim.World()
    tip = control.stylus_ik(world)
    target = world.pixel_to_world(320, 680) + 0.01 * world.screen_frame.normal
    r = tip.solve(target, -world.screen_frame.normal, sim.VIEWING_Q)
    assert r.converged and r.position_error < 1e-5
    T = tip.pose(r.q)
    assert np.allclose(T[:3, 3], target, atol=1e-5) and np.allclose(T[:3, 2], -world.screen_frame.normal, atol=1e-4)
    world.set_qpos(r.q)
    assert np.allclose(world.body_pose("stylus_tip"), T, atol=1e-12), "the IK's kinematics are the world's"
    # The hand camera's whole pose, here the viewing pose's, from a seed 0.1 rad off on every joint.
    world.set_qpos(sim.VIEWING_Q)
    view = world.camera_pose(sim.HAND_CAMERA)
    camera = control.camera_ik(world)
    r = camera.solve_pose(view[:3, 3], view[:3, :3], sim.VIEWING_Q + 0.1)
    assert r.converged, r
    world.set_qpos(r.q)
    assert np.allclose(world.camera_pose(sim.HAND_CAMERA), view, atol=1e-4)
    with pytest.raises(ValueError, match="no camera 'eye'"):
        control.ArmIk(world.core, "eye", True, control.ArmIkSettings())


def test_directions_and_errors():
    assert [control.direction_name(d) for d in ("up", 1, "2", "LEFT")] == ["up", "right", "down", "left"]
    with pytest.raises(ValueError, match="sideways"):
        control.direction_name("sideways")
    with pytest.raises(ValueError):
        control.direction_name(7)
    assert control.DIRECTIONS == game.ACTIONS == ("up", "right", "down", "left")
    with pytest.raises(TypeError):
        control.SwipeController(object())


def test_phone_out_of_reach_names_the_waypoint(tmp_path):
    far = tmp_path / "far.xml"
    far.write_text(swipes.perturbed_scene(sim.scene_path().read_text(), [1.5, 0.0, 0.0], [0.0, 0.0, 0.0]))
    world = sim.World(far)
    world.set_qpos(sim.VIEWING_Q)
    with pytest.raises(control.UnreachableWaypoint, match="'hover above start'.*out of the arm's reach"):
        control.plan_swipe(world, "up")
