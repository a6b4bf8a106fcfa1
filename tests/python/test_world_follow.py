"""World.follow: a trajectory of joint targets in one call, the touches handed to the game after it."""

import numpy as np
from baxter2048 import game, sim
from test_sim import board_center, ik, scripted_swipe, solve  # noqa: F401  (ik: the fixture)


def test_follow_in_one_call_is_the_same_as_knot_by_knot_with_the_encoders_after_each_knot(ik):  # noqa: F811
    def fresh():
        g = game.Game.from_board(np.array([[2, 0, 0, 2], [0, 0, 0, 0], [0, 4, 0, 0], [0, 0, 0, 0]]), seed=1)
        w = sim.World(game=g)
        c = board_center()
        w.set_qpos(solve(ik, w.pixel_to_world(*c) + [0, 0, 0.025]))
        return w, g, scripted_swipe(w, ik, c, (c[0] - 150, c[1]))

    whole, g1, plan = fresh()
    encoders = []
    touches = whole.follow(plan, encoders=encoders)
    knots, g2, _ = fresh()
    each, touches_each = [], []
    for u in plan:
        touches_each += knots.follow(u[None])
        each.append(np.asarray(knots.qpos)[:7].copy())
    assert len(encoders) == len(plan) and all(e.shape == (7,) for e in encoders)
    assert np.array_equal(np.array(encoders), np.array(each))
    assert touches == touches_each and [t.direction for t in touches] == ["left"]
    assert whole.moves == knots.moves and np.array_equal(g1.board, g2.board) and g1.moves == 1
    assert whole.time == knots.time
