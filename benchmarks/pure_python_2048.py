"""A straightforward pure-Python 2048 engine, the way a typical Python 2048 environment is written
(lists of lists, a loop per line, `random` for spawns). It is the baseline the C++ engine's batched
Python call is measured against, and tests/python/test_pure_python_baseline.py checks that it
plays by the same rules."""

from __future__ import annotations

import random


def slide_line(line: list[int]) -> tuple[list[int], int]:
    """Slide one line toward index 0, merging each pair once."""
    tiles = [v for v in line if v]
    out, gain, i = [], 0, 0
    while i < len(tiles):
        if i + 1 < len(tiles) and tiles[i] == tiles[i + 1]:
            out.append(2 * tiles[i])
            gain += 2 * tiles[i]
            i += 2
        else:
            out.append(tiles[i])
            i += 1
    return out + [0] * (4 - len(out)), gain


def slide(board: list[list[int]], action: int) -> tuple[list[list[int]], int]:
    """0 up, 1 right, 2 down, 3 left."""
    new = [[0] * 4 for _ in range(4)]
    total = 0
    for k in range(4):
        if action == 3:
            cells = [(k, c) for c in range(4)]
        elif action == 1:
            cells = [(k, 3 - c) for c in range(4)]
        elif action == 0:
            cells = [(r, k) for r in range(4)]
        else:
            cells = [(3 - r, k) for r in range(4)]
        line, gain = slide_line([board[r][c] for r, c in cells])
        total += gain
        for (r, c), v in zip(cells, line):
            new[r][c] = v
    return new, total


class PurePythonGame:
    def __init__(self, seed: int = 0):
        self.rng = random.Random(seed)
        self.board = [[0] * 4 for _ in range(4)]
        self.score = 0
        self.spawn()
        self.spawn()

    def spawn(self) -> None:
        empty = [(r, c) for r in range(4) for c in range(4) if self.board[r][c] == 0]
        if empty:
            r, c = self.rng.choice(empty)
            self.board[r][c] = 4 if self.rng.random() < 0.1 else 2

    def legal_actions(self) -> list[int]:
        return [a for a in range(4) if slide(self.board, a)[0] != self.board]

    def step(self, action: int) -> bool:
        new, gain = slide(self.board, action)
        if new == self.board:
            return False
        self.board, self.score = new, self.score + gain
        self.spawn()
        return True


def play_random(n_games: int, seed: int = 0) -> int:
    """Random legal moves until each game is over; returns the number of moves made."""
    rng = random.Random(seed ^ 0x5EED)
    steps = 0
    for i in range(n_games):
        g = PurePythonGame(seed + i)
        while True:
            legal = g.legal_actions()
            if not legal:
                break
            g.step(rng.choice(legal))
            steps += 1
    return steps
