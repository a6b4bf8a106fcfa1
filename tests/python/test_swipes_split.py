"""The report's replay of the phone panel's splits (swipes.split_harmless): nothing to replay on an
exact panel (it reports every physics step and never splits)."""

from __future__ import annotations

from baxter2048 import control, sim, swipes


def test_split_harmless_is_none_for_an_exact_panel():
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    _, result = control.SwipeController(world, threads=1, max_iterations=0).swipe("right")
    assert swipes.split_harmless(world, result, 1) is None
