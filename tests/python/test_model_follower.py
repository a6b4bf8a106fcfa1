"""ModelFollower: the robot's model plays a move's knots on its own thread - the same joints as stepping
it in turn, the model put back as it was, its errors where they can be seen, and a forked child served."""

import multiprocessing as mp

import numpy as np
import pytest
from baxter2048 import sim
from baxter2048.robot.model_follower import ModelFollower


def _knots(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return sim.VIEWING_Q + np.cumsum(rng.normal(0, 0.004, (n, 7)), axis=0)


def _stepped(world, q0, qdot0, ctrl0, chunks) -> np.ndarray:
    saved = world.get_state()
    state = {k: np.array(v, dtype=np.float64, copy=True) if k != "time" else v for k, v in saved.items()}
    state["qpos"][:7], state["qvel"][:7], state["ctrl"][:7] = q0, qdot0, ctrl0
    world.set_state(state)
    out = []
    for command, substeps in chunks:
        for u in command:
            world.core.set_ctrl(u)
            world.core.step(substeps)
            out.append(np.asarray(world.core.get_state()[1], dtype=np.float64)[:7])
    world.set_state(saved)
    return np.array(out)


@pytest.fixture(scope="module")
def world():
    w = sim.World()
    w.set_qpos(sim.VIEWING_Q)
    w.step(50, ctrl=sim.VIEWING_Q)
    return w


def test_the_follower_gives_the_joints_of_stepping_the_model_in_turn_and_puts_it_back(world):
    q0, qdot0 = np.asarray(world.qpos)[:7] + 0.01, np.asarray(world.qvel)[:7]
    chunks = [(_knots(30, 1), 6), (_knots(1, 2), 6), (_knots(5, 3), 3)]
    before = {k: np.array(v, copy=True) for k, v in world.get_state().items()}
    f = ModelFollower(world, q0, qdot0, sim.VIEWING_Q)
    for command, substeps in chunks:
        f.add(command, substeps)
    joints = f.joints()
    after = world.get_state()
    for k, v in before.items():
        np.testing.assert_array_equal(np.asarray(after[k]), v, err_msg=k)
    np.testing.assert_array_equal(joints, _stepped(world, q0, qdot0, sim.VIEWING_Q, chunks))
    assert joints.shape == (36, 7)
    with pytest.raises(RuntimeError, match="done"):
        f.add(_knots(1, 4))


def test_an_error_of_the_model_comes_out_of_joints_and_the_model_is_put_back(world):
    before = np.array(world.qpos, copy=True)
    f = ModelFollower(world, before[:7] + 0.02, np.zeros(7), sim.VIEWING_Q)
    f.add(_knots(3, 5))
    f.add(np.full((2, 7), np.nan))  # not finite: the model's set_ctrl refuses it
    f.add(_knots(3, 6))
    with pytest.raises(ValueError, match="not finite"):
        f.joints()
    np.testing.assert_array_equal(np.asarray(world.qpos), before)
    g = ModelFollower(world, before[:7], np.zeros(7), sim.VIEWING_Q)
    g.add(np.full((1, 7), np.nan))
    g.close()  # a failed move's: waits, puts back, keeps quiet
    np.testing.assert_array_equal(np.asarray(world.qpos), before)


def _in_child(queue) -> None:
    w = sim.World()
    f = ModelFollower(w, sim.VIEWING_Q, np.zeros(7), sim.VIEWING_Q)
    f.add(_knots(4, 7))
    queue.put(f.joints().shape)


def test_a_forked_child_gets_a_worker_of_its_own(world):
    f = ModelFollower(world, sim.VIEWING_Q, np.zeros(7), sim.VIEWING_Q)  # the parent's worker thread runs
    f.add(_knots(2, 8))
    f.joints()
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_in_child, args=(queue,))
    child.start()
    child.join(60)
    if child.is_alive():
        child.kill()
        pytest.fail("the forked child's follower never ran (the parent's worker thread is not in the child)")
    assert child.exitcode == 0 and queue.get(timeout=5) == (4, 7)
