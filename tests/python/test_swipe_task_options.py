"""The swipe's task settings reach the planner by name (dwells on the drag's ends), and execution
measures the tracking where the tip is wanted: a plan aimed at a glass moved against the arm's sag is
measured on the believed glass, not on the moved one."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import control, sim


def test_task_settings_by_name_rest_the_reference_on_the_drags_ends():
    s = control.planner_settings(threads=1, task={"dwell_start": 5, "dwell_end": 4, "swipe_length": 0.006})
    assert (s.task.dwell_start, s.task.dwell_end, s.task.swipe_length) == (5, 4, 0.006)
    with pytest.raises(ValueError, match="unknown swipe task setting 'dwell'"):
        control.planner_settings(task={"dwell": 5})
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    dwells = {"dwell_start": 5, "dwell_end": 4}
    plan = control.SwipeController(world, threads=1, max_iterations=0, task=dwells).plan("up")
    t0, t1 = plan.waypoints[1][2], plan.waypoints[3][2]
    tip = plan.reference_tip
    assert np.array_equal(tip[t0], tip[t0 + 5]) and not np.array_equal(tip[t0 + 5], tip[t0 + 6])
    assert np.allclose(tip[t1 - 4], tip[t1], atol=1e-12, rtol=0) and not np.allclose(tip[t1 - 5], tip[t1], atol=1e-9)
    with pytest.raises(ValueError, match="dwell_start"):
        control.SwipeController(world, threads=1, max_iterations=0, task={"dwell_start": 10, "dwell_end": 8}).plan("up")


def test_tracking_is_measured_on_the_reference_moved_by_the_intended_offset():
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    ctl = control.SwipeController(world, threads=1, max_iterations=4)
    plan = ctl.plan("up")
    state = world.get_state()
    here = control.execute(world, plan)
    world.set_state(state)
    offset = 1e-3 * np.asarray(plan.screen.right)  # 1 mm across an upward swipe, in the glass' plane
    moved = control.execute(world, plan, intended_offset=offset)
    assert here.tracking_plane_rms_mm < 0.3
    assert moved.tracking_plane_rms_mm == pytest.approx(1.0, abs=here.tracking_plane_max_mm + 1e-6)
    assert np.array_equal(here.tip, moved.tip)  # the same execution, measured elsewhere
    with pytest.raises(ValueError, match="intended_offset"):
        control.execute(world, plan, intended_offset=[0.0, np.nan, 0.0])
