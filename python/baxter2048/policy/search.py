"""The agents that need no training: uniform random play and expectimax search over the C++ engine.
Every agent has `reset()` and `act(board) -> int`, where board is the 4x4 array of tile values the
agent sees (read by the camera on the robot)."""

from __future__ import annotations

import numpy as np

from baxter2048 import game
from baxter2048._core import game as _g


class RandomAgent:
    """Uniform over the legal moves."""

    name = "random"

    def __init__(self, seed: int = 0):
        self.seed = seed
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self.seed = seed
        self.rng = np.random.default_rng(self.seed)

    def act(self, board) -> int:
        legal = game.legal_actions(board)
        if not legal:
            raise ValueError("no legal action: the game is over")
        return int(legal[self.rng.integers(len(legal))])


# Named expectimax settings. "fast" is the <= 5 ms a move setting of `evaluate --agent expectimax`:
# depth distinct tiles - 2, at least 3, capped at 4 - except that a search that evaluated fewer than
# 80,000 positions (a crowded board) is repeated one deeper, up to 6 (the C++ defaults extend_nodes
# and extend_max_depth of ExpectimaxSettings; the extension never applies to "deep", whose cap is
# above it, nor to a time budget).
EXPECTIMAX_PRESETS = {
    "fast": dict(min_depth=3, max_depth=4, prob_cutoff=1e-4),
    "deep": dict(min_depth=3, max_depth=8, prob_cutoff=1e-4),  # for the robot: a move takes seconds anyway
}


def expectimax_settings(preset: str = "fast", *, min_depth=None, max_depth=None, prob_cutoff=None,
                        time_budget_s: float = 0.0):
    """The C++ search settings of a named preset, with any field overridden."""
    if preset not in EXPECTIMAX_PRESETS:
        raise ValueError(f"unknown expectimax preset {preset!r}; choose from {sorted(EXPECTIMAX_PRESETS)}")
    cfg = dict(EXPECTIMAX_PRESETS[preset])
    for key, val in (("min_depth", min_depth), ("max_depth", max_depth), ("prob_cutoff", prob_cutoff)):
        if val is not None:
            cfg[key] = val
    s = _g.ExpectimaxSettings()
    s.min_depth, s.max_depth, s.prob_cutoff = int(cfg["min_depth"]), int(cfg["max_depth"]), cfg["prob_cutoff"]
    s.time_budget_s = float(time_budget_s)
    if s.min_depth < 1 or s.max_depth < s.min_depth:
        raise ValueError(f"need 1 <= min_depth <= max_depth, got {s.min_depth}, {s.max_depth}")
    return s


class Expectimax:
    """Expectimax search over the C++ engine (max over moves, expectation over spawns)."""

    name = "expectimax"

    def __init__(self, preset: str = "fast", *, min_depth=None, max_depth=None, prob_cutoff=None,
                 time_budget_s: float = 0.0):
        s = expectimax_settings(preset, min_depth=min_depth, max_depth=max_depth, prob_cutoff=prob_cutoff,
                                time_budget_s=time_budget_s)
        self.preset = preset
        self.settings = s
        self._search = _g.Expectimax(s)
        self.last = None

    def reset(self, seed: int | None = None) -> None:
        pass

    def search(self, board) -> dict:
        """The full result: action, value, per-action values, depth, nodes."""
        self.last = self._search.search(game.to_bits(game.check_board(board)))
        return self.last

    def act(self, board) -> int:
        r = self.search(board)
        if r["action"] < 0:
            raise ValueError("no legal action: the game is over")
        return int(r["action"])
