"""A touch the phone's panel splits in two (lifted for one report in the touch's middle half) still
makes exactly one gesture, the intended one: the swipe rests on its start point and drags in the
touch's last part, so the first piece moves less than the game's 10 CSS px and the second more. And
the report's replay of the panel's splits (swipes.split_harmless) agrees with what the panel did."""

from __future__ import annotations

import pytest
from baxter2048 import _core, control, sim, swipes
from baxter2048.robot.settings import RobotSettings

PRESS_MARGIN_M = RobotSettings().press_margin_m


def _panel(seed: int, report_hz: float) -> _core.sim.TouchPanel:
    p = _core.sim.TouchPanel()
    p.report_hz, p.latency_s, p.split_prob, p.seed = report_hz, 0.03, 1.0, seed
    return p


@pytest.mark.parametrize("direction", ["up", "left"])
def test_a_split_touch_makes_one_gesture(direction):
    # As the robot plans (robot.Body): on a model whose glass lies press_margin_m (0.5 mm) below the
    # glass it believes, so that the true stylus presses that much deeper than the plan's own target.
    world, model = sim.World(), sim.World()
    pose = model.body_pose("phone").copy()
    pose[:3, 3] -= PRESS_MARGIN_M * model.screen_frame.normal
    model.set_body_pose("phone", pose)
    model.set_qpos(sim.VIEWING_Q)
    plan = control.SwipeController(model, threads=1, max_iterations=6).plan(direction)
    outcomes = []
    for seed, hz in [(0, 60.0), (1, 90.0), (2, 120.0), (3, 180.0), (4, 240.0), (5, 75.0)]:
        world.set_qpos(sim.VIEWING_Q)
        world.core.touch_panel = _panel(seed, hz)  # every touch split, somewhere in its middle half
        world.clear_touch_log()
        result = control.execute(world, plan)
        events = world.touch_events()
        outcomes.append((seed, hz, events["split"], [t.gesture for t in result.touches], result.registered_intended))
        # The replay is of the touch as the panel saw it: a swipe whose splits all make one gesture.
        assert swipes.split_harmless(world, result, control.DIRECTIONS.index(direction)) == pytest.approx(1.0, abs=0.05)
    assert all(split == 1 for _, _, split, _, _ in outcomes), outcomes
    assert all(ok for *_, ok in outcomes), outcomes


def test_split_harmless_is_none_for_an_exact_panel():
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    _, result = control.SwipeController(world, threads=1, max_iterations=0).swipe("right")
    assert swipes.split_harmless(world, result, 1) is None
