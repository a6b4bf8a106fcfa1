"""What the Q-network reads: a board as tile exponents, the paper's one-hot bitmap of the current state
and the previous (state, action) pairs, the one history of those pairs that the trainer, the greedy
evaluation and the agent all keep, and the board's 8 symmetries.

A state is a 17 x 16 one-hot: row v holds the cells whose tile is 2^v (v = 0: empty), "the same value of
tiles adjacently mapped" as in the paper's Fig. 2 (b.1); the paper's 12 values (up to 2048) extended to
17 (up to 65536). The input is [s_t, s_t-1, s_t-2, a_t-1, a_t-2]: a missing state (before the game
began) is all zeros, which no real board encodes to, and a missing action likewise. The trainer's
batch loop reads the same input by the positions of its ones (`active_inputs`): about 50 of 824.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

from baxter2048 import game


def input_size(history: int = 2, num_values: int = 17) -> int:
    return (history + 1) * num_values * 16 + history * 4


def board_exponents(board) -> np.ndarray:
    """4x4 tile values -> int64[16] exponents (0 = empty); game.check_board's ValueError otherwise."""
    values = game.check_board(board).reshape(16)
    exps = np.zeros(16, np.int64)
    exps[values > 0] = np.log2(values[values > 0]).round().astype(np.int64)  # exact for powers of two
    return exps


def encode_exponents(
    exponents: np.ndarray, present: np.ndarray, actions: np.ndarray, num_values: int = 17
) -> torch.Tensor:
    """exponents int[N, H+1, 16] (0 = empty), present bool[N, H+1], actions int[N, H] (-1 = none)
    -> float32[N, input_size]. Row order of the states: current first, then older."""
    n, states, _ = exponents.shape
    history = states - 1
    block = num_values * 16
    x = torch.zeros(n, input_size(history, num_values))
    cell = torch.arange(16)
    state_offset = (torch.arange(states) * block)[:, None]
    cols = torch.from_numpy(exponents.astype(np.int64)) * 16 + cell + state_offset  # [N, H+1, 16]
    on = torch.from_numpy(np.repeat(present.astype(np.float32), 16, axis=1))
    x.scatter_(1, cols.reshape(n, -1), on)
    if history:
        acts = torch.from_numpy(actions.astype(np.int64))
        action_cols = acts.clamp(min=0) + states * block + torch.arange(history) * 4
        x.scatter_(1, action_cols, (acts >= 0).float())
    return x


def encode_boards(
    boards: np.ndarray, actions: np.ndarray, num_values: int = 17, symmetry: np.ndarray | None = None
) -> torch.Tensor:
    """The same from 64-bit boards uint64[N, H+1] (0 = no state) and actions int[N, H]; with
    `symmetry` int[N] (0..7), row i is seen through symmetry[i] (see `symmetric_view`)."""
    n, states = boards.shape
    exponents = game.exponents_bits(boards.reshape(-1)).reshape(n, states, 16)
    if symmetry is not None:
        exponents, actions = symmetric_view(exponents, actions, symmetry)
    return encode_exponents(exponents, boards != 0, actions, num_values)



class ActiveInputs(NamedTuple):
    """Rows of the input given by the positions of their ones: row i's ones are at
    columns[offsets[i]:offsets[i + 1]] (F.embedding_bag's input and offsets); rows[j] is the row of
    columns[j]."""

    columns: torch.Tensor  # int64[nnz]
    offsets: torch.Tensor  # int64[N]
    rows: torch.Tensor  # int64[nnz]

    def __len__(self) -> int:
        return len(self.offsets)

    def block(self, start: int, stop: int) -> ActiveInputs:
        """Rows start..stop-1 as their own ActiveInputs."""
        lo = int(self.offsets[start])
        hi = int(self.offsets[stop]) if stop < len(self.offsets) else len(self.columns)
        return ActiveInputs(self.columns[lo:hi], self.offsets[start:stop] - lo, self.rows[lo:hi] - start)

    def dense(self, width: int) -> torch.Tensor:
        """The rows as encode_boards gives them: float32[N, width]."""
        x = torch.zeros(len(self.offsets), width)
        x[self.rows, self.columns] = 1.0
        return x


def active_inputs(
    boards: np.ndarray, actions: np.ndarray, num_values: int = 17, symmetry: np.ndarray | None = None
) -> ActiveInputs:
    """Where encode_boards(boards, actions, num_values, symmetry) is 1, row by row (it is 0 elsewhere)."""
    n, states = boards.shape
    exponents = game.exponents_bits(boards.reshape(-1)).reshape(n, states, 16).astype(np.int64)
    acts = np.asarray(actions, np.int64)
    if symmetry is not None:
        exponents, acts = symmetric_view(exponents, acts, symmetry)
    history = acts.shape[1]
    block = num_values * 16
    state_cols = exponents * 16 + np.arange(16) + (np.arange(states) * block)[:, None]  # [N, H+1, 16]
    action_cols = acts.clip(min=0) + states * block + np.arange(history) * 4
    cols = np.concatenate([state_cols.reshape(n, -1), action_cols], axis=1)
    keep = np.concatenate([np.repeat(boards != 0, 16, axis=1), acts >= 0], axis=1)
    counts = keep.sum(axis=1)
    offsets = np.zeros(n, np.int64)
    np.cumsum(counts[:-1], out=offsets[1:])
    rows = np.repeat(np.arange(n), counts)
    return ActiveInputs(torch.from_numpy(cols[keep]), torch.from_numpy(offsets), torch.from_numpy(rows))

class History:
    """The current state and the H previous (state, action) pairs of n games, as the network reads them:
    states[i] = [s_t, s_t-1, ...] and actions[i] = [a_t-1, a_t-2, ...]. A state is a 64-bit board
    (state_shape (), "no state yet" 0) or a row of 16 exponents (state_shape (16,), "no state yet" -1,
    for tiles past the bitboard's 32768); "no action yet" is -1."""

    def __init__(self, n: int, history: int, state_shape: tuple[int, ...] = (), dtype=np.uint64, none=0):
        self.none = none
        self.states = np.full((n, history + 1, *state_shape), none, dtype)
        self.actions = np.full((n, history), -1, np.int8)

    def start(self, states, rows=slice(None)) -> None:
        """New games in `rows`, each at its first state."""
        self.states[rows] = self.none
        self.actions[rows] = -1
        self.states[rows, 0] = states

    def push(self, actions, states, rows=slice(None)) -> None:
        """Games `rows` took `actions` and are now in `states`: everything moves one step back in time,
        the oldest pair is forgotten."""
        self.states[rows, 1:] = self.states[rows, :-1].copy()
        self.states[rows, 0] = states
        if self.actions.shape[1]:
            self.actions[rows, 1:] = self.actions[rows, :-1].copy()
            self.actions[rows, 0] = actions

    def present(self) -> np.ndarray:
        """bool[n, H+1]: which states exist (False before the game began)."""
        return (self.states != self.none).any(axis=tuple(range(2, self.states.ndim)))

    def copy(self) -> History:
        other = History.__new__(History)
        other.none, other.states, other.actions = self.none, self.states.copy(), self.actions.copy()
        return other


# The board's 8 symmetries: k quarter turns clockwise (k % 4), then a left-right mirror if k >= 4.
# CELL_SOURCE[k][i] = the cell of the original board that lands on cell i (cells row-major, row 0 at
# the top); ACTION_IMAGE[k][a] = the move that is move a seen through the symmetry (0 up, 1 right,
# 2 down, 3 left; a clockwise turn sends up to right). tests/python/test_dqn.py checks both against
# the game engine: slide(view(b), ACTION_IMAGE[a]) == view(slide(b, a)).
def _symmetry_tables() -> tuple[np.ndarray, np.ndarray]:
    sources, images = [], []
    for k in range(8):
        target = np.empty(16, np.int64)  # where each original cell goes
        for r in range(4):
            for c in range(4):
                rr, cc = r, c
                for _ in range(k % 4):
                    rr, cc = cc, 3 - rr
                if k >= 4:
                    cc = 3 - cc
                target[4 * r + c] = 4 * rr + cc
        source = np.empty(16, np.int64)
        source[target] = np.arange(16)
        image = np.array([(a + k % 4) % 4 for a in range(4)])
        if k >= 4:
            image = np.array([0, 3, 2, 1])[image]
        sources.append(source)
        images.append(image)
    return np.stack(sources), np.stack(images)


CELL_SOURCE, ACTION_IMAGE = _symmetry_tables()


def symmetric_view(exponents: np.ndarray, actions: np.ndarray, symmetry: np.ndarray):
    """exponents int[N, S, 16], actions int[N, H] (-1 = none), symmetry int[N] -> the same seen through
    each row's symmetry."""
    k = np.asarray(symmetry, np.int64)
    viewed = np.take_along_axis(exponents, CELL_SOURCE[k][:, None, :], axis=2)
    acts = np.asarray(actions, np.int64)
    mapped = np.where(acts >= 0, np.take_along_axis(ACTION_IMAGE[k], acts.clip(min=0), axis=1), -1)
    return viewed, mapped
