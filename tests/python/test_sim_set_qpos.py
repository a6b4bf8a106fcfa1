"""World.set_qpos refuses a NaN or infinite joint position with a ValueError that names it, and leaves
the world as it was."""

import numpy as np
import pytest
from baxter2048 import sim


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_qpos_is_a_value_error_and_the_world_is_unchanged(bad):
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    world.step(5, ctrl=sim.VIEWING_Q)
    before = world.get_state()
    q = np.array(sim.VIEWING_Q, dtype=np.float64)
    q[2] = bad
    with pytest.raises(ValueError, match=r"qpos\[2\]"):
        world.set_qpos(q)
    after = world.get_state()
    for key in ("time", "qpos", "qvel", "ctrl"):
        assert np.array_equal(before[key], after[key]), key
    world.step(1)  # and it still steps
    assert np.isfinite(world.qpos).all()
