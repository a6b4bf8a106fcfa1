"""The DQN's replay memory. A transition is (input of s_t, a_t, r, input of s_t+n, done, discount); an
input is its H+1 states as 64-bit bitboards and its H previous actions, so an entry is ~66 bytes
(30,000 transitions in about 2 MB)."""

from __future__ import annotations

import numpy as np
import torch


class ReplayMemory:
    ARRAYS = (
        "boards",
        "prev_actions",
        "action",
        "reward",
        "next_boards",
        "next_prev_actions",
        "next_legal",
        "done",
        "discount",
    )

    def __init__(self, capacity: int, history: int, rng: np.random.Generator, replacement: str = "random"):
        if replacement not in ("random", "fifo"):
            raise ValueError(f"replacement must be 'random' or 'fifo', got {replacement!r}")
        self.capacity, self.rng, self.replacement = capacity, rng, replacement
        self.boards = np.zeros((capacity, history + 1), np.uint64)
        self.prev_actions = np.full((capacity, history), -1, np.int8)
        self.action = np.zeros(capacity, np.int8)
        self.reward = np.zeros(capacity, np.float32)
        self.next_boards = np.zeros((capacity, history + 1), np.uint64)
        self.next_prev_actions = np.full((capacity, history), -1, np.int8)
        self.next_legal = np.zeros((capacity, 4), np.bool_)
        self.done = np.zeros(capacity, np.bool_)
        self.discount = np.zeros(capacity, np.float32)
        self.size = 0
        self.next_slot = 0  # fifo only

    @property
    def nbytes(self) -> int:
        return sum(getattr(self, name).nbytes for name in self.ARRAYS)

    def __len__(self) -> int:
        return self.size

    def add(
        self, boards, prev_actions, action, reward, next_boards, next_prev_actions, next_legal, done, discount
    ) -> None:
        """One transition; when full, it overwrites a random entry (the paper's "one of the existing
        entries is replaced") or, with replacement 'fifo', the oldest."""
        if self.size < self.capacity:
            i = self.size
            self.size += 1
        elif self.replacement == "random":
            i = int(self.rng.integers(self.capacity))
        else:
            i = self.next_slot
        self.next_slot = (i + 1) % self.capacity
        self.boards[i], self.prev_actions[i], self.action[i], self.reward[i] = boards, prev_actions, action, reward
        self.next_boards[i], self.next_prev_actions[i] = next_boards, next_prev_actions
        self.next_legal[i], self.done[i], self.discount[i] = next_legal, done, discount

    def add_many(
        self, boards, prev_actions, action, reward, next_boards, next_prev_actions, next_legal, done, discount
    ) -> None:
        """Many transitions (arrays with a row each), into free entries first, then replacing as add does."""
        k = len(action)
        slots = np.empty(k, np.int64)
        free = min(k, self.capacity - self.size)
        slots[:free] = np.arange(self.size, self.size + free)
        self.size += free
        if free:
            self.next_slot = self.size % self.capacity
        if k > free:
            if self.replacement == "random":
                slots[free:] = self.rng.integers(self.capacity, size=k - free)
            else:
                slots[free:] = (self.next_slot + np.arange(k - free)) % self.capacity
        if k:
            self.next_slot = int(slots[-1] + 1) % self.capacity
        values = (boards, prev_actions, action, reward, next_boards, next_prev_actions, next_legal, done, discount)
        for name, value in zip(self.ARRAYS, values, strict=True):
            getattr(self, name)[slots] = value

    def sample(self, batch_size: int) -> np.ndarray:
        """Indices of a uniform minibatch (with replacement)."""
        return self.rng.integers(self.size, size=batch_size)

    def state_dict(self) -> dict:
        out = {"size": self.size, "next_slot": self.next_slot}
        for name in self.ARRAYS:
            a = getattr(self, name)[: self.size]
            out[name] = torch.from_numpy(a.view(np.int64) if a.dtype == np.uint64 else a.copy())
        return out

    def load_state_dict(self, state: dict) -> None:
        self.size, self.next_slot = int(state["size"]), int(state["next_slot"])
        for name in self.ARRAYS:
            a = state[name].numpy()
            getattr(self, name)[: self.size] = a.view(np.uint64) if name.endswith("boards") else a
