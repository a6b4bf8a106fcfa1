"""The batch loop's games: `num_envs` training games stepped in one call on the C++ engine
(TransitionBatch: each game exactly Game(seed)), their transitions into the replay memory with n-step
returns, rewarded by `reward.step_rewards` from the heuristics the engine returns with each step.

An episode ends at the goal tile (with stop_at_goal) or when no move is left; its game then starts the
next episode, with the next episode seed. The episodes are the single loop's (episode e has seed
episode_seed(e) and its spawns), played num_envs at a time, so they interleave in the replay memory.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import numpy as np
import torch

from baxter2048 import game
from baxter2048._core.game import TransitionBatch
from baxter2048.policy.encoding import History
from baxter2048.policy.replay import ReplayMemory
from baxter2048.policy.reward import step_rewards


class BatchCollector:
    """The games, their (state, action) histories, and each game's last n_step steps whose return is not
    complete yet (`pending`, oldest first)."""

    PENDING = ("pending_boards", "pending_actions", "pending_action", "pending_reward", "pending_count")

    def __init__(self, cfg, memory: ReplayMemory, episode_seed: Callable[[int], int]):
        n, h, k = cfg.num_envs, cfg.history, cfg.n_step
        self.cfg, self.memory, self.episode_seed = cfg, memory, episode_seed
        self.target_exponent = int(cfg.target).bit_length() - 1
        self.games = TransitionBatch(n)
        self.history = History(n, h)
        self.legal = np.zeros((n, 4), np.bool_)  # the moves that change each game's board now
        self.episode = np.full(n, -1, np.int64)  # the episode each game plays
        self.episode_actions: list[list[int]] = [[] for _ in range(n)]
        self.episodes_started = 0
        self.pending_boards = np.zeros((n, k, h + 1), np.uint64)
        self.pending_actions = np.full((n, k, h), -1, np.int8)
        self.pending_action = np.zeros((n, k), np.int8)
        self.pending_reward = np.zeros((n, k), np.float64)
        self.pending_count = np.zeros(n, np.int64)
        for i in range(n):
            self.start_episode(i)

    def start_episode(self, i: int) -> None:
        """Game i begins the next episode."""
        self.episode[i] = self.episodes_started
        self.episodes_started += 1
        self.games.start(i, self.episode_seed(int(self.episode[i])))
        self.begin(i)

    def begin(self, i: int) -> None:
        bits = self.games.game(i).bits
        self.history.start(bits, rows=i)
        self.legal[i] = game.legal_mask_bits(np.array([bits], np.uint64))[0]
        self.episode_actions[i] = []
        self.pending_count[i] = 0

    def step(self, actions: np.ndarray, first_step: int, episodes_log: list) -> None:
        """Games 0 .. len(actions)-1 make their moves (legal ones), as environment steps first_step + 1,
        first_step + 2, ...; the others sit the step out. Their transitions go into the memory; each
        episode that ends is logged and its game starts the next."""
        cfg, m = self.cfg, len(actions)
        moves = np.full(len(self.legal), -1, np.int64)
        moves[:m] = actions
        out = self.games.step(moves)
        before_exp, after_exp = out.features_before[:m, 3], out.features_after[:m, 3]
        reached = (before_exp < self.target_exponent) & (after_exp >= self.target_exponent)
        next_legal = out.legal[:m]
        lost = ~next_legal.any(axis=1)
        terminal = lost | (reached & cfg.stop_at_goal)
        reward = step_rewards(cfg, out.features_before[:m], out.features_after[:m], out.gain[:m], reached, lost,
                              terminal)
        rows = np.arange(m)
        count = self.pending_count[:m]
        self.pending_boards[rows, count] = self.history.states[:m]
        self.pending_actions[rows, count] = self.history.actions[:m]
        self.pending_action[rows, count] = actions
        self.pending_reward[rows, count] = reward
        self.pending_count[:m] += 1
        self.history.push(actions, out.bits[:m], rows=slice(0, m))
        self.legal[:m] = next_legal
        for i in range(m):
            self.episode_actions[i].append(int(actions[i]))
        # n-step: the oldest pending step's return is complete once n steps follow it or the game ends.
        complete = rows[(self.pending_count[:m] == cfg.n_step) & ~terminal]
        if len(complete):
            self.store(complete, np.zeros(len(complete), np.int64), next_legal[complete], False)
            for name in self.PENDING[:-1]:
                a = getattr(self, name)
                a[complete, :-1] = a[complete, 1:].copy()
            self.pending_count[complete] -= 1
        for i in rows[terminal]:
            oldest = np.arange(self.pending_count[i])
            self.store(np.full(len(oldest), i), oldest, np.repeat(next_legal[i : i + 1], len(oldest), 0), True)
            episodes_log.append({"step": first_step + int(i) + 1, "max_tile": 1 << int(after_exp[i]),
                                 "moves": int(out.moves[i]), "score": int(out.score[i])})
            self.start_episode(int(i))

    def store(self, games: np.ndarray, first: np.ndarray, next_legal: np.ndarray, done: bool) -> None:
        """The transitions from pending step first[j] of game games[j] to its game's state now: the return
        of the rewards from that step on, and the discount of the value after them."""
        gamma, count = self.cfg.gamma, self.pending_count[games]
        ret, discount = np.zeros(len(games)), np.ones(len(games))
        for lag in range(self.cfg.n_step):  # ret += discount * r, discount *= gamma, as far as pending goes
            on = first + lag < count
            step_reward = self.pending_reward[games, np.minimum(first + lag, self.cfg.n_step - 1)]
            ret = np.where(on, ret + discount * step_reward, ret)
            discount = np.where(on, discount * gamma, discount)
        self.memory.add_many(
            self.pending_boards[games, first], self.pending_actions[games, first], self.pending_action[games, first],
            ret, self.history.states[games], self.history.actions[games], next_legal,
            np.full(len(games), done), discount,
        )

    # -- checkpoints: the games are rebuilt from their seeds and moves --------------------------------------
    def state_dict(self) -> dict:
        state = {name: torch.from_numpy(np.ascontiguousarray(getattr(self, name))) for name in self.PENDING}
        state["pending_boards"] = torch.from_numpy(self.pending_boards.view(np.int64).copy())
        return {
            **state,
            "episode": torch.from_numpy(self.episode.copy()),
            "episodes_started": self.episodes_started,
            "episode_actions": [list(a) for a in self.episode_actions],
            "history_boards": torch.from_numpy(self.history.states.view(np.int64).copy()),
            "history_actions": torch.from_numpy(self.history.actions.copy()),
        }

    def load_state_dict(self, state: dict, source: str = "checkpoint") -> None:
        for name in self.PENDING:
            a = state[name].numpy()
            getattr(self, name)[...] = a.view(np.uint64) if name == "pending_boards" else a
        self.episode[:] = state["episode"].numpy()
        self.episodes_started = int(state["episodes_started"])
        self.history.states[...] = state["history_boards"].numpy().view(np.uint64)
        self.history.actions[...] = state["history_actions"].numpy()
        for i, actions in enumerate(state["episode_actions"]):
            self.games.start(i, self.episode_seed(int(self.episode[i])))
            moves = np.full(len(self.legal), -1, np.int64)
            for a in actions:  # the engine is deterministic under its seed
                moves[i] = a
                self.games.step(moves)
            bits = self.games.game(i).bits
            if bits != int(self.history.states[i, 0]):
                # Only when the engine's spawn sequence changed since the checkpoint was written (a new
                # build): the interrupted episode cannot be rebuilt, so it is dropped and the next begins.
                print(f"warning: {source}: replaying game {i}'s interrupted episode did not give the saved board "
                      "(the game engine changed?); it is dropped and the game starts a new episode", file=sys.stderr)
                self.start_episode(i)
                continue
            self.legal[i] = game.legal_mask_bits(np.array([bits], np.uint64))[0]
            self.episode_actions[i] = list(actions)
