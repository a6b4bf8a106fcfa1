import numpy as np
import pytest
from baxter2048 import game
from baxter2048 import policy as agents


def test_same_seed_same_game():
    def play(seed):
        g, r = game.Game(seed), agents.RandomAgent(seed)
        boards = []
        while not g.over:
            g.step(r.act(g.board))
            boards.append(g.board.copy())
        return boards, g.score

    a, b, c = play(5), play(5), play(6)
    assert len(a[0]) == len(b[0]) and all(np.array_equal(x, y) for x, y in zip(a[0], b[0]))
    assert a[1] == b[1]
    assert len(a[0]) != len(c[0]) or a[1] != c[1]


def test_game_plays_past_2048_and_records_when_it_was_reached():
    board = np.array([[1024, 1024, 0, 0], [0] * 4, [0] * 4, [0] * 4])
    g = game.Game.from_board(board, seed=1)
    assert g.reached_2048_at is None and not g.won
    assert g.step("left") == (True, 2048)
    assert g.max_tile == 2048 and g.reached_2048_at == 1 and g.won
    assert not g.over
    assert g.step("right")[0] or g.step("down")[0]  # still playing ("Keep going")


def test_game_attributes_and_words():
    g = game.Game(0)
    assert g.board.shape == (4, 4) and np.count_nonzero(g.board) == 2
    assert g.score == 0 and g.moves == 0 and not g.over
    assert set(g.legal_actions()) <= {0, 1, 2, 3}
    for word, code in zip(game.ACTIONS, range(4)):
        assert game.parse_action(word) == code
        assert game.parse_action(word.upper()) == code


@pytest.mark.parametrize(
    "board, match",
    [
        (np.full((4, 4), 3), "not a power of two"),
        (np.array([[-2, 0, 0, 0]] + [[0] * 4] * 3), "negative"),
        (np.zeros((3, 4)), "shape"),
        (np.zeros((4, 4)) + 0.5, "integer"),
        (np.array([[1, 0, 0, 0]] + [[0] * 4] * 3), "power of two"),
    ],
)
def test_bad_boards_raise_value_error_naming_the_problem(board, match):
    with pytest.raises(ValueError, match=match):
        game.slide(board, 0)


def test_one_direction_type_names_the_actions():
    """game.Direction (the C++ enum) is the one direction type: its numbers are the actions, its names
    the words, and anything that takes an action takes a Direction, an integer (numpy's too) or a word."""
    assert [int(d) for d in game.Direction.__members__.values()] == [0, 1, 2, 3]
    assert game.ACTIONS == ("up", "right", "down", "left")
    assert (game.UP, game.RIGHT, game.DOWN, game.LEFT) == (0, 1, 2, 3)
    for d, word in zip(game.Direction.__members__.values(), game.ACTIONS):
        assert game.parse_action(d) == game.parse_action(word) == game.parse_action(np.int64(int(d))) == int(d)
        assert game.direction_name(d) == game.direction_name(int(d)) == word
    board = np.array([[2, 2, 0, 0]] + [[0] * 4] * 3)
    assert np.array_equal(game.slide(board, game.Direction.LEFT)[0], game.slide(board, "left")[0])


@pytest.mark.parametrize("action", [4, -1, "sideways", 1.5, None, True, np.bool_(False), "up "])
def test_bad_actions_raise_value_error(action):
    with pytest.raises(ValueError):
        game.slide(np.zeros((4, 4), int), action)
    with pytest.raises(ValueError):
        game.Game(0).step(action)


def test_slide_holds_65536_but_the_bitboard_says_it_cannot():
    board = np.array([[32768, 32768, 0, 0], [0] * 4, [0] * 4, [0] * 4])
    after, gain = game.slide(board, "left")
    assert after[0, 0] == 65536 and gain == 65536
    with pytest.raises(ValueError, match="exceeds"):
        game.Game.from_board(after)


def test_heuristics_are_separate_and_ordered():
    sorted_board = np.array([[16, 8, 4, 2], [8, 4, 2, 0], [4, 2, 0, 0], [2, 0, 0, 0]])
    messy = np.array([[2, 16, 2, 16], [16, 2, 16, 2], [0, 0, 0, 0], [0, 0, 0, 0]])
    assert game.monotonicity(sorted_board) == 0 > game.monotonicity(messy)
    assert game.smoothness(sorted_board) > game.smoothness(messy)
    assert game.free_tiles(sorted_board) == 6 and game.free_tiles(messy) == 8
    assert game.max_value(sorted_board) == 4
    assert game.evaluate(sorted_board) > game.evaluate(messy)
    bits = np.array([game.to_bits(sorted_board), game.to_bits(messy)], np.uint64)
    h = game.heuristics_bits(bits)
    assert h[0].tolist() == [game.monotonicity(sorted_board), game.smoothness(sorted_board), 6, 4]


def test_expectimax_beats_random_on_the_same_seeds():
    ex = agents.Expectimax(min_depth=1, max_depth=2)
    best = []
    for seed in range(2):
        g = game.Game(seed)
        while not g.over and g.moves < 300:
            g.step(ex.act(g.board))
        best.append(g.max_tile)
    rand = [game.play_random_game(s)["max_tile"] for s in range(50)]
    assert min(best) >= 256 and max(rand) <= 256 and np.mean(rand) < 150


def test_one_board_validation_bounds_the_tiles_and_names_the_cell():
    """game.check_board is the one validation (slide, the heuristics, the DQN's encoding and the search
    use it): a tile above 65536 is an error, never an overflow, and the message names the cell."""
    from baxter2048.policy import encoding

    big = np.zeros((4, 4), np.int64)
    big[2, 1] = 2**17
    for call in (lambda b: game.slide(b, 0), encoding.board_exponents, game.legal_actions):
        with pytest.raises(ValueError, match=r"row 2, column 1.*above the largest tile 65536"):
            call(big)
    huge = np.zeros((4, 4), np.uint64)
    huge[0, :2] = 2**62
    with pytest.raises(ValueError, match="above the largest tile"):
        game.slide(huge, 3)
    ok = np.zeros((4, 4), np.int64)
    ok[0, :2] = 65536
    assert game.check_board(ok.astype(np.float64)).dtype == np.int64
    assert encoding.board_exponents(ok)[:2].tolist() == [16, 16]
