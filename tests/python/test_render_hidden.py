"""Rendering leaves out the geoms an opaque box face filling the view hides (cpp/sim/hidden_geoms.h):
the frames are the same to the last bit as with every geom drawn (BAXTER2048_DRAW_HIDDEN=1)."""

import numpy as np
import pytest
from baxter2048 import game, sim


def _world(monkeypatch, draw_hidden: bool):
    w = sim.World(game=game.Game(3))
    if draw_hidden:
        monkeypatch.setenv("BAXTER2048_DRAW_HIDDEN", "1")  # read at the world's first render
    w.set_qpos(sim.VIEWING_Q)
    w.hand_image()
    monkeypatch.delenv("BAXTER2048_DRAW_HIDDEN", raising=False)
    return w


@pytest.fixture(scope="module")
def worlds():
    mp = pytest.MonkeyPatch()
    try:
        yield _world(mp, draw_hidden=False), _world(mp, draw_hidden=True)
    finally:
        mp.undo()


def test_the_hand_cameras_frames_are_those_with_every_geom_drawn_and_the_table_hides_the_floor(worlds):
    lean, full = worlds
    rng = np.random.default_rng(5)
    dropped = []
    for k in range(12):
        q = np.asarray(sim.VIEWING_Q) + (rng.normal(0.0, 0.12, 7) if k else 0.0)
        for w in (lean, full):
            w.set_qpos(q)
        a, b = lean.hand_image(), full.hand_image()
        assert np.array_equal(a, b), f"pose {k}: {int((a != b).any(-1).sum())} pixels differ"
        assert full.core.render_dropped == 0
        dropped.append(lean.core.render_dropped)
    assert dropped[0] >= 1, "at the viewing pose the table fills the view: the floor beneath is not drawn"
    assert sum(d > 0 for d in dropped) >= 6


def test_a_view_where_the_floor_shows_drops_nothing_and_is_the_same(worlds):
    lean, full = worlds
    for w in (lean, full):
        w.set_qpos(sim.VIEWING_Q)
    a, b = lean.render(sim.OVERVIEW_CAMERA, 320, 240), full.render(sim.OVERVIEW_CAMERA, 320, 240)
    assert lean.core.render_dropped == 0
    assert np.array_equal(a, b)
