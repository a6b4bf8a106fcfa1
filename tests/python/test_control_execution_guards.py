"""The swipe planner and executor claim their World like every World call: a second thread that steps
the world while a swipe executes (or is planned) gets ConcurrentUseError, never a crash."""

import threading

import numpy as np
from baxter2048 import _core, control, sim


def test_a_second_thread_cannot_step_a_world_while_a_swipe_executes():
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    controller = control.SwipeController(world, max_iterations=2)
    plan = controller.plan("left")
    world.set_qpos(sim.VIEWING_Q)
    outcome = {"refused": 0, "stepped": 0, "errors": []}
    executing = threading.Event()
    done = threading.Event()

    def other():
        executing.wait()
        while not done.is_set():
            try:
                world.step(1)
                outcome["stepped"] += 1
            except sim.ConcurrentUseError as e:
                assert "one thread at a time" in str(e)
                outcome["refused"] += 1
                outcome["inside"] = outcome.get("inside", set()) | {str(e).split(" is inside ")[-1].split(";")[0]}
            except Exception as e:  # noqa: BLE001 - reported below
                outcome["errors"].append(e)
                return

    t = threading.Thread(target=other)
    t.start()
    executing.set()
    try:
        while True:  # the other thread may be inside a step when this one starts: then try again
            try:
                execution = _core.control.execute(world.core, plan, True)
                break
            except sim.ConcurrentUseError:
                continue
    finally:
        done.set()
        t.join()
    assert not outcome["errors"], outcome["errors"]
    assert outcome["refused"] > 0, "the other thread never ran during the 3 s swipe"
    # The whole execution holds the world (not just each of its physics steps).
    assert "control.execute" in outcome["inside"], outcome["inside"]
    assert np.isfinite(execution.peak_force)


def test_a_plan_is_refused_from_an_arm_far_from_its_start():
    """Executing a plan from another start pose used to drag the arm across the workspace into the
    phone; now it is a ValueError naming the joint, and the world is untouched."""
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    plan = control.SwipeController(world, max_iterations=1).plan("up")
    far = np.asarray(sim.VIEWING_Q, dtype=np.float64).copy()
    far[1] += 0.6
    world.set_qpos(far)
    t0 = world.time
    try:
        _core.control.execute(world.core, plan, True)
    except ValueError as e:
        assert "from the plan's start on joint right_s1" in str(e), str(e)
    else:
        raise AssertionError("a plan from 0.6 rad away was executed")
    assert world.time == t0
    assert np.allclose(world.qpos[:7], far)
