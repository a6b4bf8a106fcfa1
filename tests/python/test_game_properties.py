"""Property tests of the slide rules (hypothesis)."""

import numpy as np
from baxter2048 import game
from hypothesis import given, settings
from hypothesis import strategies as st

tiles = st.sampled_from([0, 0, 0, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048])
boards = st.lists(tiles, min_size=16, max_size=16).map(lambda v: np.array(v, dtype=np.int64).reshape(4, 4))
actions = st.integers(0, 3)


@settings(max_examples=400, deadline=None)
@given(boards, actions)
def test_tile_sum_is_preserved(board, action):
    after, gain = game.slide(board, action)
    assert after.sum() == board.sum()
    assert gain >= 0 and gain % 4 == 0 or gain == 0


def _lines(board, action):
    """The four lines of a board, each read from the wall the tiles move toward."""
    b = np.asarray(board)
    if action == 0:
        return [b[:, c] for c in range(4)]
    if action == 2:
        return [b[::-1, c] for c in range(4)]
    if action == 3:
        return [b[r, :] for r in range(4)]
    return [b[r, ::-1] for r in range(4)]


@settings(max_examples=400, deadline=None)
@given(boards, actions)
def test_a_tile_merges_at_most_once_a_move(board, action):
    after, gain = game.slide(board, action)
    made = 0
    for line_in, line_out in zip(_lines(board, action), _lines(after, action)):
        tiles = [int(v) for v in line_in if v]
        out = [int(v) for v in line_out]
        nonzero = [v for v in out if v]
        assert out[: len(nonzero)] == nonzero  # packed against the wall
        i = 0
        for v in nonzero:  # each output tile is one input tile or a pair of equal neighbours
            if tiles[i] == v:
                i += 1
            else:
                assert tiles[i] == tiles[i + 1] and 2 * tiles[i] == v, (board, action, after)
                made += v
                i += 2
        assert i == len(tiles)
    assert made == gain


@settings(max_examples=300, deadline=None)
@given(boards)
def test_directions_are_rotations_and_mirrors_of_one_another(board):
    left, gl = game.slide(board, "left")
    right, gr = game.slide(np.fliplr(board), "right")
    assert np.array_equal(np.fliplr(right), left) and gl == gr
    up, gu = game.slide(board.T, "up")
    assert np.array_equal(up.T, left) and gu == gl
    down, gd = game.slide(np.flipud(board.T), "down")
    assert np.array_equal(np.flipud(down).T, left) and gd == gl


@settings(max_examples=300, deadline=None)
@given(boards, actions, st.integers(0, 2**32))
def test_moved_iff_changed(board, action, seed):
    g = game.Game.from_board(board, seed)
    after, _ = game.slide(board, action)
    moved, _ = g.step(action)
    assert moved == (not np.array_equal(after, board))
    if moved:
        assert np.count_nonzero(g.board) == np.count_nonzero(after) + 1  # one tile added
    else:
        assert np.array_equal(g.board, board)
    assert (action in game.legal_actions(board)) == moved
