"""The iLQR swipe controller from Python: a planned swipe registers its direction in the world and
moves the game, the plan's arrays are consistent and finite, bad input and an unreachable phone give
clear errors, and a warm re-solve starts where the cold one ended."""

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
    _, _, plan, result, _ = left_swipe
    N = 250
    assert plan.x.shape == (N + 1, 21) and plan.u.shape == (N, 7) and plan.K.shape == (N, 7, 21)
    for a in (plan.x, plan.u, plan.K, plan.predicted_tip, plan.reference_tip):
        assert np.isfinite(a).all()
    assert plan.polyline.shape == (5, 3)
    assert [w[0] for w in plan.waypoints] == ["hover above start", "touch start", "midway", "touch end", "lift off"]
    assert np.all(np.diff(plan.cost) <= 0), "accepted iterations never increase the cost"
    assert plan.iterations >= 1 and len(plan.mu) == plan.iterations
    assert set(plan.timings) >= {"linearize_s", "backward_s", "forward_s", "solve_s"}
    assert abs(plan.knot_duration - 0.012) < 1e-12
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
    assert plans[0].timings["interpolated_knots"] > plans[0].timings["linearized_knots"]
    world = sim.World(game=game.Game(seed=3))
    world.set_qpos(sim.VIEWING_Q)
    exact = control.SwipeController(world, max_iterations=3, ilqr={"derivative_skip": 1}).plan("up")
    assert exact.timings["interpolated_knots"] == 0
    with pytest.raises(ValueError, match="unknown iLQR setting"):
        control.SwipeController(world, ilqr={"derivative_skipping": 2})


def test_directions_and_errors():
    assert [control.direction_name(d) for d in ("up", 1, "2", "LEFT")] == ["up", "right", "down", "left"]
    with pytest.raises(ValueError, match="sideways"):
        control.direction_name("sideways")
    with pytest.raises(ValueError):
        control.direction_name(7)
    with pytest.raises(TypeError):
        control.SwipeController(object())


def test_phone_out_of_reach_names_the_waypoint(tmp_path):
    far = tmp_path / "far.xml"
    far.write_text(swipes.perturbed_scene(sim.scene_path().read_text(), [1.5, 0.0, 0.0], [0.0, 0.0, 0.0]))
    world = sim.World(far)
    world.set_qpos(sim.VIEWING_Q)
    with pytest.raises(control.UnreachableWaypoint, match="'hover above start'.*out of the arm's reach"):
        control.plan_swipe(world, "up")
