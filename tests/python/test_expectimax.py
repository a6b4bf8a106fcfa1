"""The expectimax agent through Python: presets, per-action values against a plain recursion written
here from the definition, and the deeper search of crowded boards."""

import numpy as np
import pytest
from baxter2048 import game, policy
from baxter2048._core import game as _g
from baxter2048.policy import search

CROWDED = np.array([[2048, 1024, 512, 256], [16, 32, 64, 128], [8, 4, 2, 4], [2, 0, 0, 8]])


def reference_value(board, action, depth, cutoff=1e-4):
    """Expectimax value of `action` on `board`: chance layers counted below the move, spawns 2 (0.9)
    and 4 (0.1) on every empty cell, branches below the cut-off scored statically."""

    def chance(b, prob, d):
        if prob < cutoff or d >= depth:
            return _g.expectimax_eval(game.to_bits(b))
        cells = list(zip(*np.nonzero(b == 0)))
        p = prob / len(cells)
        total = 0.0
        for r, c in cells:
            for tile, w in ((2, 0.9), (4, 0.1)):
                nb = b.copy()
                nb[r, c] = tile
                total += w * best(nb, p * w, d)
        return total / len(cells)

    def best(b, prob, d):
        vals = [chance(game.slide(b, a)[0], prob, d + 1) for a in game.legal_actions(b)]
        return max(vals, default=0.0)

    after, _ = game.slide(board, action)
    return 0.0 if np.array_equal(after, board) else chance(after, 1.0, 0)


def test_values_match_a_plain_recursion():
    # Four distinct tiles: the adaptive depth is min_depth itself, and nothing here is cheap enough
    # to be worth deepening past it (distinct - 2 = 2).
    board = np.array([[16, 8, 4, 2], [8, 4, 2, 0], [4, 2, 0, 0], [2, 16, 8, 4]])
    r = search.Expectimax("fast", min_depth=2, max_depth=2).search(board)
    assert r["depth"] == 2
    for a in range(4):
        assert r["values"][a] == pytest.approx(reference_value(board, a, 2), rel=1e-6), a
    assert r["action"] == int(np.argmax(r["values"]))


def test_fast_preset_searches_a_crowded_board_past_its_cap():
    r = search.Expectimax("fast").search(CROWDED)
    assert r["depth"] > 4  # max_depth 4 caps only searches that are expensive
    assert r["values"][0] == 0.0  # up does not move anything
    assert r["action"] == int(np.argmax(r["values"]))
    again = search.Expectimax("fast").search(CROWDED)
    assert again == r  # deterministic: node counts, not clocks, decide the depth


def test_presets_and_bad_settings():
    s = search.expectimax_settings("fast")
    assert (s.min_depth, s.max_depth, s.prob_cutoff, s.time_budget_s) == (3, 4, 1e-4, 0.0)
    assert search.expectimax_settings("deep").max_depth == 8
    with pytest.raises(ValueError, match="preset"):
        search.expectimax_settings("fastest")
    with pytest.raises(ValueError, match="min_depth"):
        search.Expectimax("fast", min_depth=5, max_depth=4)
    with pytest.raises(ValueError, match="no legal action"):
        lost = np.array([[2, 4, 2, 4], [4, 2, 4, 2], [2, 4, 2, 4], [4, 2, 4, 2]])
        search.Expectimax("fast").act(lost)


def test_deepening_settings_are_visible_and_settable_from_python():
    s = search.expectimax_settings("fast")
    assert s.extend_nodes == 80_000 and s.extend_max_depth == 6
    s.extend_nodes = 0
    assert s.extend_nodes == 0


def test_make_agent_builds_each_named_policy_and_rejects_others():
    assert isinstance(policy.make_agent("random", seed=3), search.RandomAgent)
    assert policy.make_agent("expectimax").settings.max_depth == 4
    assert policy.make_agent("expectimax:deep").settings.max_depth == 8
    assert policy.make_agent("dqn").name == "dqn"
    with pytest.raises(ValueError, match="unknown agent"):
        policy.make_agent("minimax")
    with pytest.raises(ValueError, match="preset"):
        policy.make_agent("expectimax:fastest")
