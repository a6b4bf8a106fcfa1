"""The benchmark's pure-Python baseline must play by the same rules as the engine it is compared with."""

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
import pure_python_2048  # noqa: E402
from baxter2048 import game  # noqa: E402


def test_pure_python_slide_agrees_with_the_engine():
    rng = np.random.default_rng(0)
    for _ in range(2000):
        board = np.where(rng.random((4, 4)) < 0.4, 0, 2 ** rng.integers(1, 11, (4, 4)))
        for a in range(4):
            ours, gain = game.slide(board, a)
            theirs, their_gain = pure_python_2048.slide(board.tolist(), a)
            assert ours.tolist() == theirs and gain == their_gain


def test_pure_python_games_end_and_count_moves():
    steps = pure_python_2048.play_random(3, seed=1)
    assert 3 * 40 < steps < 3 * 1000
