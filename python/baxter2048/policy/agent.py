"""The trained Q-network as a player: `DQNAgent.load().reset()`, then `act(board) -> action` each move.
What the robot imports: the encoding and the network, nothing of the training."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from baxter2048 import game
from baxter2048.policy.encoding import History, board_exponents, encode_exponents
from baxter2048.policy.network import SHIPPED_WEIGHTS, WEIGHTS_FORMAT, QNetwork, network_from_file


def legal_from_exponents(exps: np.ndarray) -> np.ndarray:
    """bool[4]: the moves that change the board (bitboard fast path; the general slide past 32768)."""
    if exps.max() <= 15:
        bits = int((exps.astype(np.uint64) << (np.arange(16, dtype=np.uint64) * np.uint64(4))).sum())
        return game.legal_mask_bits(np.array([bits], np.uint64))[0]
    values = np.where(exps > 0, np.left_shift(1, exps), 0).reshape(4, 4)
    return np.array([not np.array_equal(game.slide(values, a)[0], values) for a in range(4)])


class DQNAgent:
    """The trained Q-network as a player. It keeps the last (state, action) pairs of its game itself
    (call reset() at a new game) and never returns an illegal move."""

    name = "dqn"

    def __init__(self, network: QNetwork, meta: dict | None = None, path: Path | None = None):
        self.network = network.eval()
        self.meta = meta or {}
        self.path = path
        self.reset()

    @classmethod
    def load(cls, path: str | Path | None = None) -> DQNAgent:
        """From a weights file or a training checkpoint; None = the shipped assets/dqn.pt."""
        path = SHIPPED_WEIGHTS if path is None else Path(path)
        net, obj = network_from_file(path)
        return cls(
            net, obj.get("meta") if obj["format"] == WEIGHTS_FORMAT else {"config": obj["config"]}, path
        )

    def reset(self, seed: int | None = None) -> None:
        """A new game: forget the history. (seed: the agent interface's; the policy is greedy.)"""
        # states as exponent rows, not bitboards: the network reads tiles up to 65536
        self._history = History(1, self.network.history, (16,), np.int64, none=-1)
        self._last_action: int | None = None  # the move made on the history's current state

    @torch.no_grad()
    def q_values(self, board) -> np.ndarray:
        """Q-values of the four actions for `board` as the next state of the kept history (no update)."""
        return self._q(self._next_history(board_exponents(board)))

    def _next_history(self, exps: np.ndarray) -> History:
        if exps.max() >= self.network.num_values:
            raise ValueError(
                f"board has tile 2^{exps.max()}, beyond the network's largest value "
                f"2^{self.network.num_values - 1}"
            )
        h = self._history.copy()
        if self._last_action is None:
            h.start(exps)
        else:
            h.push(self._last_action, exps)
        return h

    def _q(self, h: History) -> np.ndarray:
        x = encode_exponents(np.maximum(h.states, 0), h.present(), h.actions, self.network.num_values)
        with torch.no_grad():
            return self.network(x)[0].numpy()

    def act(self, board) -> int:
        exps = board_exponents(board)
        legal = legal_from_exponents(exps)
        if not legal.any():
            raise ValueError("no legal action: the game is over")
        h = self._next_history(exps)
        action = int(np.argmax(np.where(legal, self._q(h), -np.inf)))
        self._history, self._last_action = h, action
        return action
