"""Deep Q-learning for 2048, after the paper (Yoon, Kim, Choi), trained on the C++ engine.

Readable top to bottom, like CleanRL's dqn.py:

  1. the input bitmap: the paper's 16 x 12 one-hot (value x cell), extended to 17 values (0, 2 .. 65536),
     for the current state plus the two previous (state, action) pairs; the board's 8 symmetries
     (rotations, reflections) for --symmetry-augment;
  2. the Q-network: three fully connected hidden layers of 500 ReLU units, 4 outputs;
  3. the replay memory: 64-bit boards, not one-hots (30,000 transitions in about 2 MB);
  4. the reward: the goal-tile reward plus heuristic shaping far below it;
  5. epsilon-greedy acting with illegal moves masked (they are never executed);
  6. greedy evaluation of many games at once;
  7. train(): the loop, with periodic evaluation, checkpoints, a learning curve;
  8. DQNAgent: the trained policy for other code (`DQNAgent.load().act(board)`);
  9. the `baxter2048 train-dqn` command.

Seeds. Training games use seeds >= 2**40 (TRAIN_SEED_BASE), the periodic validation games seeds
from 2**39 (VALIDATION_SEED_BASE); every seed below 2**39 is therefore unseen by training and free for
test evaluation (`evaluate --agent dqn`, and the final evaluation here, use 0, 1, 2, ...).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shlex
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from baxter2048 import game

TRAIN_SEED_BASE = 2**40
VALIDATION_SEED_BASE = 2**39
SHIPPED_WEIGHTS = Path(__file__).resolve().parent / "assets" / "dqn.pt"
WEIGHTS_FORMAT = "baxter2048-dqn-weights"
CHECKPOINT_FORMAT = "baxter2048-dqn-checkpoint"
REACH_TILES = (64, 128, 256, 512, 1024, 2048)
# Settings a resumed run may change: they decide how long it runs and how it is watched, not what it learns.
RESUME_MAY_CHANGE = {"steps", "eval_every", "eval_games", "checkpoint_every"}


# --------------------------------------------------------------------------------------------------
# 0. Hyperparameters. Every one is a named argument; the default is the paper's value where the paper
#    gives one. Where it gives none, the comment says what was chosen and why.
# --------------------------------------------------------------------------------------------------
@dataclass
class DQNConfig:
    # run
    steps: int = field(
        default=300_000,
        metadata={
            "help": "environment steps (one learning iteration each after learning_starts); paper: not given"
        },
    )
    seed: int = field(default=0, metadata={"help": "seeds network init, exploration and training games"})
    target: int = field(default=256, metadata={"help": "goal tile: reaching it gives goal_reward"})
    # the paper's input and network
    history: int = field(
        default=2, metadata={"help": "previous (state, action) pairs in the input (paper: 2)"}
    )
    num_values: int = field(
        default=17,
        metadata={"help": "one-hot values a cell: 0, 2 .. 2^(n-1) (paper: 12, up to 2048; 17 reaches 65536)"},
    )
    hidden: str = field(default="500,500,500", metadata={"help": "hidden layer widths (paper: 3 x 500 ReLU)"})
    # the paper's exploration, memory and learning
    epsilon_start: float = field(default=1.0, metadata={"help": "paper: 1.0"})
    epsilon_end: float = field(default=0.05, metadata={"help": "paper: 0.05"})
    epsilon_decay_every: int = field(
        default=2000, metadata={"help": "learning iterations per epsilon step (paper: 2,000)"}
    )
    epsilon_decay_step: float = field(
        default=0.05,
        metadata={"help": "epsilon decrement per step (paper: not given; 0.05 reaches 0.05 after 38,000)"},
    )
    replay_size: int = field(default=30_000, metadata={"help": "replay memory size (paper: 30,000)"})
    replay_replacement: str = field(
        default="random",
        metadata={
            "help": "when full, overwrite a 'random' entry (paper: 'one of the existing entries is "
            "replaced') or the oldest ('fifo')",
            "choices": ("random", "fifo"),
        },
    )
    batch_size: int = field(default=16, metadata={"help": "minibatch (paper: 16)"})
    learning_starts: int = field(
        default=1000,
        metadata={"help": "steps of play before the first learning iteration (paper: not given)"},
    )
    train_every: int = field(
        default=1,
        metadata={
            "help": "environment steps per learning iteration (paper: 1, a backward step after every action)"
        },
    )
    target_update_every: int = field(
        default=1000,
        metadata={"help": "learning iterations between target network copies (paper: 'periodically')"},
    )
    gamma: float = field(default=0.95, metadata={"help": "discount (paper: not given)"})
    learning_rate: float = field(
        default=1e-4, metadata={"help": "Adam step size (paper: Adam, rate not given)"}
    )
    loss: str = field(
        default="mse",
        metadata={
            "help": "TD loss: 'mse' (the paper's squared error) or 'huber'",
            "choices": ("mse", "huber"),
        },
    )
    # the paper's reward: the goal tile, plus heuristic shaping far below it
    goal_reward: float = field(default=1.0, metadata={"help": "reward when the goal tile first appears"})
    stop_at_goal: bool = field(
        default=True,
        metadata={"help": "the training episode ends at the goal tile (a won game, as in the paper)"},
    )
    shaping: str = field(
        default="state",
        metadata={
            "help": "heuristic shaping: 'state' (scale x weighted heuristics of the new state, the paper's), "
            "'potential' (scale x (gamma*phi(s') - phi(s)), policy-invariant), or 'none'",
            "choices": ("state", "potential", "none"),
        },
    )
    shaping_scale: float = field(
        default=0.01, metadata={"help": "scale of the heuristic reward: far below goal_reward"}
    )
    w_monotonicity: float = field(default=1.0, metadata={"help": "heuristic weight (classic AI's 1.0)"})
    w_smoothness: float = field(default=0.1, metadata={"help": "heuristic weight (classic AI's 0.1)"})
    w_free_tiles: float = field(default=2.7, metadata={"help": "weight of log(free tiles + 1) (classic 2.7)"})
    w_max_value: float = field(
        default=1.0, metadata={"help": "weight of the max exponent (classic AI's 1.0)"}
    )
    # beyond the paper (each off by default, each measured in MODELS.md)
    double_dqn: bool = field(default=False, metadata={"help": "double DQN target (van Hasselt et al. 2016)"})
    n_step: int = field(default=1, metadata={"help": "n-step returns (1 = the paper's one-step target)"})
    score_reward: float = field(
        default=0.0, metadata={"help": "better shaping: + this x (merge gain / goal tile) a step"}
    )
    loss_penalty: float = field(
        default=0.0, metadata={"help": "better shaping: - this when the game is lost"}
    )
    lr_schedule: str = field(
        default="constant",
        metadata={
            "help": "'constant' Adam rate, or 'linear': from --learning-rate at step 0 down to "
            "--learning-rate-final at --steps (the later, smaller steps stop the policy drifting)",
            "choices": ("constant", "linear"),
        },
    )
    learning_rate_final: float = field(
        default=1e-5, metadata={"help": "the Adam rate at the last step with --lr-schedule linear"}
    )
    symmetry_augment: bool = field(
        default=False,
        metadata={
            "help": "learn each sampled transition through a random one of the board's 8 symmetries "
            "(rotations and reflections, actions mapped with them; the rules are invariant under them)"
        },
    )
    # engineering
    fused_adam: bool = field(
        default=True,
        metadata={
            "help": "torch's fused CPU Adam (same maths, ~6x faster step; see benchmarks/bench_dqn.py)"
        },
    )
    eval_every: int = field(default=25_000, metadata={"help": "steps between greedy validation evaluations"})
    eval_games: int = field(
        default=200, metadata={"help": "validation games (seeds from 2**39) an evaluation"}
    )
    checkpoint_every: int = field(default=25_000, metadata={"help": "steps between resumable checkpoints"})

    def hidden_sizes(self) -> list[int]:
        try:
            sizes = [int(h) for h in str(self.hidden).split(",") if h.strip()]
        except ValueError:
            raise ValueError(
                f"hidden must be comma-separated layer widths like '500,500,500', got {self.hidden!r}"
            ) from None
        if not sizes or min(sizes) < 1:
            raise ValueError(f"hidden must list positive layer widths, got {self.hidden!r}")
        return sizes

    def validate(self) -> None:
        if self.lr_schedule not in ("constant", "linear"):
            raise ValueError(f"lr_schedule must be 'constant' or 'linear', got {self.lr_schedule!r}")
        if not self.learning_rate_final > 0:
            raise ValueError(f"learning_rate_final must be > 0, got {self.learning_rate_final}")
        if self.target < 4 or self.target & (self.target - 1):
            raise ValueError(f"target must be a tile value (a power of two >= 4), got {self.target}")
        if self.target > game.MAX_BITBOARD_TILE:
            raise ValueError(
                f"target {self.target} is above the engine's largest tile {game.MAX_BITBOARD_TILE}"
            )
        for name in (
            "steps",
            "replay_size",
            "batch_size",
            "epsilon_decay_every",
            "target_update_every",
            "train_every",
            "n_step",
            "eval_every",
            "eval_games",
            "checkpoint_every",
        ):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.history < 0 or self.num_values < 16:
            raise ValueError(f"need history >= 0 and num_values >= 16, got {self.history}, {self.num_values}")
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {self.gamma}")
        if not 0.0 <= self.epsilon_end <= self.epsilon_start <= 1.0:
            raise ValueError("need 0 <= epsilon_end <= epsilon_start <= 1")
        self.hidden_sizes()


# --------------------------------------------------------------------------------------------------
# 1. The input bitmap. A state is a 17 x 16 one-hot: row v holds the cells whose tile is 2^v (v = 0:
#    empty), "the same value of tiles adjacently mapped" as in the paper's Fig. 2 (b.1). The input is
#    [s_t, s_t-1, s_t-2, a_t-1, a_t-2]: a missing state (before the game began) is all zeros, which no
#    real board encodes to, and a missing action likewise.
# --------------------------------------------------------------------------------------------------
def input_size(history: int = 2, num_values: int = 17) -> int:
    return (history + 1) * num_values * 16 + history * 4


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


# --------------------------------------------------------------------------------------------------
# 2. The Q-network: three fully connected layers of 500 ReLU units, one output per action.
# --------------------------------------------------------------------------------------------------
class QNetwork(nn.Module):
    def __init__(self, history: int = 2, num_values: int = 17, hidden: tuple[int, ...] = (500, 500, 500)):
        super().__init__()
        self.history, self.num_values, self.hidden = history, num_values, tuple(hidden)
        layers: list[nn.Module] = []
        width = input_size(history, num_values)
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, 4))
        self.layers = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.layers(x)


def masked_argmax(q: torch.Tensor, legal: torch.Tensor) -> torch.Tensor:
    """Best legal action a row (illegal moves are never chosen)."""
    return q.masked_fill(~legal, -math.inf).argmax(dim=1)


# --------------------------------------------------------------------------------------------------
# 3. The replay memory. A transition is (input of s_t, a_t, r, input of s_t+n, done, discount); an
#    input is its H+1 boards as 64-bit bitboards and its H previous actions, so an entry is ~66 bytes.
# --------------------------------------------------------------------------------------------------
class ReplayMemory:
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

    @property
    def nbytes(self) -> int:
        return sum(getattr(self, name).nbytes for name in self.ARRAYS)

    def __len__(self) -> int:
        return self.size

    def add(
        self, boards, prev_actions, action, reward, next_boards, next_prev_actions, next_legal, done, discount
    ) -> None:
        if self.size < self.capacity:
            i = self.size
            self.size += 1
        elif self.replacement == "random":
            i = int(self.rng.integers(self.capacity))
        else:
            i = self.next_slot
        self.next_slot = (i + 1) % self.capacity
        self.boards[i], self.prev_actions[i], self.action[i], self.reward[i] = (
            boards,
            prev_actions,
            action,
            reward,
        )
        self.next_boards[i], self.next_prev_actions[i] = next_boards, next_prev_actions
        self.next_legal[i], self.done[i], self.discount[i] = next_legal, done, discount

    def sample(self, batch_size: int) -> np.ndarray:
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


# --------------------------------------------------------------------------------------------------
# 4. The reward. The paper: the goal reward "when a tile marked with a goal number comes out", and the
#    four heuristics (monotonicity, smoothness, free tiles, max value; the C++ functions) as a guide
#    whose reward is "much lower than the ultimate reward".
# --------------------------------------------------------------------------------------------------
def heuristic_value(bits: int, cfg: DQNConfig) -> float:
    """phi(s): the weighted heuristics of a board (game.evaluate's formula with the config's weights)."""
    mono, smooth, free, max_exp = game.heuristics_bits(np.array([bits], np.uint64))[0]
    return (
        cfg.w_monotonicity * mono
        + cfg.w_smoothness * smooth
        + cfg.w_free_tiles * math.log(free + 1.0)
        + cfg.w_max_value * max_exp
    )


def step_reward(
    cfg: DQNConfig,
    bits_before: int,
    bits_after: int,
    gain: int,
    reached_goal: bool,
    lost: bool,
    terminal: bool,
) -> float:
    r = cfg.goal_reward if reached_goal else 0.0
    if cfg.shaping == "state":
        r += cfg.shaping_scale * heuristic_value(bits_after, cfg)
    elif cfg.shaping == "potential":
        phi_after = 0.0 if terminal else heuristic_value(bits_after, cfg)
        r += cfg.shaping_scale * (cfg.gamma * phi_after - heuristic_value(bits_before, cfg))
    r += cfg.score_reward * gain / cfg.target
    if lost:
        r -= cfg.loss_penalty
    return r


# --------------------------------------------------------------------------------------------------
# 5. Exploration: epsilon from 1.0 down to 0.05 in steps, every 2,000 learning iterations.
# --------------------------------------------------------------------------------------------------
def epsilon_at(cfg: DQNConfig, learning_iterations: int) -> float:
    stages = learning_iterations // cfg.epsilon_decay_every
    return max(cfg.epsilon_end, cfg.epsilon_start - stages * cfg.epsilon_decay_step)


class History:
    """The current state and the H previous (state, action) pairs of one game, as the network reads them."""

    def __init__(self, history: int):
        self.boards = np.zeros(history + 1, np.uint64)  # [s_t, s_t-1, ...], 0 = none yet
        self.actions = np.full(history, -1, np.int8)  # [a_t-1, a_t-2, ...], -1 = none yet

    def start(self, bits: int) -> None:
        self.boards[:] = 0
        self.actions[:] = -1
        self.boards[0] = bits

    def push(self, action: int, next_bits: int) -> None:
        self.boards[1:] = self.boards[:-1].copy()
        self.boards[0] = next_bits
        if len(self.actions):
            self.actions[1:] = self.actions[:-1].copy()
            self.actions[0] = action


# --------------------------------------------------------------------------------------------------
# 6. Greedy evaluation of many games at once (one batched forward pass a move for all live games).
# --------------------------------------------------------------------------------------------------
@torch.no_grad()
def play_greedy_games(network: QNetwork, seeds, max_moves: int = 1_000_000) -> dict:
    """Plays one game a seed to its end with the greedy masked policy. Returns numpy arrays:
    max_tile, score, moves, and moves_to[tile] (moves made when `tile` first appeared, -1 if never)."""
    seeds = [int(s) for s in seeds]
    n, h = len(seeds), network.history
    games = [game.Game(s) for s in seeds]
    boards = np.zeros((n, h + 1), np.uint64)
    boards[:, 0] = [g.bits for g in games]
    actions = np.full((n, h), -1, np.int8)
    moves_to = {t: np.full(n, -1, np.int64) for t in REACH_TILES}
    live = np.arange(n)
    while len(live):
        legal = game.legal_mask_bits(boards[live, 0])
        still = legal.any(axis=1) & (np.array([games[i].moves for i in live]) < max_moves)
        live, legal = live[still], legal[still]
        if not len(live):
            break
        q = network(encode_boards(boards[live], actions[live], network.num_values))
        chosen = masked_argmax(q, torch.from_numpy(legal)).numpy()
        for i, a in zip(live, chosen, strict=True):
            games[i].step(int(a))
        boards[live, 1:] = boards[live, :-1]
        boards[live, 0] = [games[i].bits for i in live]
        if h:
            actions[live, 1:] = actions[live, :-1]
            actions[live, 0] = chosen
        max_exp = game.exponents_bits(boards[live, 0]).max(axis=1)
        for t in REACH_TILES:
            first = (moves_to[t][live] < 0) & (max_exp >= int(math.log2(t)))
            moves_to[t][live[first]] = [games[i].moves for i in live[first]]
    return {
        "max_tile": np.array([g.max_tile for g in games]),
        "score": np.array([g.score for g in games]),
        "moves": np.array([g.moves for g in games]),
        "moves_to": moves_to,
    }


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def summarize_games(results: dict) -> dict:
    """Reach rates with 95 % CIs, and mean moves to each reached tile."""
    n = len(results["max_tile"])
    out = {
        "games": n,
        "mean_score": float(results["score"].mean()),
        "mean_moves": float(results["moves"].mean()),
        "reach": {},
    }
    for t in REACH_TILES:
        hit = results["moves_to"][t] >= 0
        lo, hi = wilson_interval(int(hit.sum()), n)
        out["reach"][str(t)] = {
            "rate": float(hit.mean()),
            "ci95": [lo, hi],
            "mean_moves_to": float(results["moves_to"][t][hit].mean()) if hit.any() else None,
        }
    return out


# --------------------------------------------------------------------------------------------------
# Weights and checkpoints. Everything saved loads with torch.load(..., weights_only=True).
# --------------------------------------------------------------------------------------------------
def _torch_load(path: Path) -> dict:
    if not path.is_file():
        raise FileNotFoundError(f"DQN weights file not found: {path}")
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a damaged file
        raise ValueError(
            f"cannot read DQN weights/checkpoint {path}: the file is damaged or not a torch "
            f"file ({type(exc).__name__}: {str(exc)[:200]})"
        ) from exc
    if not isinstance(obj, dict) or obj.get("format") not in (WEIGHTS_FORMAT, CHECKPOINT_FORMAT):
        raise ValueError(f"{path} is not a baxter2048 DQN weights or checkpoint file")
    return obj


def network_from_file(path: Path) -> tuple[QNetwork, dict]:
    obj = _torch_load(path)
    arch = obj["architecture"]
    net = QNetwork(int(arch["history"]), int(arch["num_values"]), tuple(int(h) for h in arch["hidden"]))
    state = obj["state_dict"] if obj["format"] == WEIGHTS_FORMAT else obj["online"]
    try:
        net.load_state_dict({k: v.float() for k, v in state.items()})
    except (RuntimeError, KeyError) as exc:
        raise ValueError(f"{path}: its weights do not fit the network it describes ({exc})") from exc
    net.eval()
    return net, obj


def save_weights(path: Path, net: QNetwork, meta: dict, half: bool = True) -> None:
    """The shippable file: architecture + weights (float16 by default: half the size, same argmax moves
    in the evaluation MODELS.md reports) + how they were made."""
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: (v.half() if half else v.clone()) for k, v in net.state_dict().items()}
    obj = {
        "format": WEIGHTS_FORMAT,
        "version": 1,
        "architecture": {"history": net.history, "num_values": net.num_values, "hidden": list(net.hidden)},
        "state_dict": state,
        "meta": meta,
    }
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    tmp.replace(path)


# --------------------------------------------------------------------------------------------------
# 7. Training.
# --------------------------------------------------------------------------------------------------
class Trainer:
    """The training state (so that it can be checkpointed and resumed bit for bit) and its loop."""

    def __init__(self, cfg: DQNConfig, out: Path):
        cfg.validate()
        self.cfg, self.out = cfg, out
        self.run_dir = out.parent
        torch.manual_seed(cfg.seed)
        self.rng = np.random.default_rng(cfg.seed)
        hidden = tuple(cfg.hidden_sizes())
        self.online = QNetwork(cfg.history, cfg.num_values, hidden)
        self.target_net = QNetwork(cfg.history, cfg.num_values, hidden)
        self.target_net.load_state_dict(self.online.state_dict())
        self.optimizer = torch.optim.Adam(
            self.online.parameters(), lr=cfg.learning_rate, fused=bool(cfg.fused_adam) or None
        )
        self.memory = ReplayMemory(cfg.replay_size, cfg.history, self.rng, cfg.replay_replacement)
        self.goal_exponent = int(math.log2(cfg.target))
        self.step = 0
        self.learning_iterations = 0
        self.episode = -1
        self.episode_actions: list[int] = []
        self.pending: deque = deque()  # the last n (input, action, reward) of this episode, for n-step
        self.history = History(cfg.history)
        self.game: game.Game | None = None
        self.log: dict = {"evaluations": [], "episodes": [], "losses": []}
        self.best_rate = -1.0
        self.loss_sum, self.loss_count = 0.0, 0
        self.wall_s = 0.0
        self.cpu_s = 0.0  # this process's CPU time: the machine is shared, so wall time overstates the cost

    # -- episodes --------------------------------------------------------------------------------------
    def episode_seed(self, episode: int) -> int:
        return TRAIN_SEED_BASE + self.cfg.seed * 10_000_000 + episode

    def new_episode(self) -> None:
        self.episode += 1
        self.game = game.Game(self.episode_seed(self.episode))
        self.episode_actions = []
        self.pending.clear()
        self.history.start(self.game.bits)

    # -- acting ----------------------------------------------------------------------------------------
    @torch.no_grad()
    def choose_action(self, legal: np.ndarray) -> int:
        epsilon = epsilon_at(self.cfg, self.learning_iterations)
        if self.rng.random() < epsilon:
            choices = np.flatnonzero(legal)
            return int(choices[self.rng.integers(len(choices))])
        x = encode_boards(self.history.boards[None], self.history.actions[None], self.cfg.num_values)
        return int(masked_argmax(self.online(x), torch.from_numpy(legal[None]))[0])

    def env_step(self) -> None:
        cfg = self.cfg
        if self.game is None:
            self.new_episode()
        bits = self.game.bits
        legal = game.legal_mask_bits(np.array([bits], np.uint64))[0]
        action = self.choose_action(legal)
        before_boards, before_actions = self.history.boards.copy(), self.history.actions.copy()
        max_before = self.game.max_tile
        _, gain = self.game.step(action)
        self.episode_actions.append(action)
        next_bits = self.game.bits
        next_legal = game.legal_mask_bits(np.array([next_bits], np.uint64))[0]
        reached_goal = max_before < cfg.target <= self.game.max_tile
        lost = not next_legal.any()
        terminal = lost or (reached_goal and cfg.stop_at_goal)
        reward = step_reward(cfg, bits, next_bits, gain, reached_goal, lost, terminal)
        self.history.push(action, next_bits)
        self.pending.append((before_boards, before_actions, action, reward))
        # n-step: the oldest pending step's return is complete once n steps follow it or the game ends.
        if len(self.pending) == cfg.n_step or terminal:
            while self.pending:
                self.store_oldest_pending(next_legal, terminal)
                if not terminal:
                    break
        if terminal:
            self.log["episodes"].append(
                {
                    "step": self.step + 1,
                    "max_tile": self.game.max_tile,
                    "moves": self.game.moves,
                    "score": self.game.score,
                }
            )
            self.game = None

    def store_oldest_pending(self, next_legal: np.ndarray, terminal: bool) -> None:
        ret, discount = 0.0, 1.0
        for *_, r in self.pending:
            ret += discount * r
            discount *= self.cfg.gamma
        boards, actions, action, _ = self.pending.popleft()
        self.memory.add(
            boards,
            actions,
            action,
            ret,
            self.history.boards,
            self.history.actions,
            next_legal,
            terminal,
            discount,
        )

    # -- learning --------------------------------------------------------------------------------------
    def learn(self) -> float:
        cfg, m = self.cfg, self.memory
        idx = m.sample(cfg.batch_size)
        action, legal_next = m.action[idx].astype(np.int64), m.next_legal[idx]
        symmetry = None
        if cfg.symmetry_augment:  # one symmetry a transition: its state, next state, actions and mask
            k = self.rng.integers(8, size=len(idx))
            symmetry = np.concatenate([k, k])
            action = ACTION_IMAGE[k, action]
            legal_next = np.take_along_axis(legal_next, np.argsort(ACTION_IMAGE[k], axis=1), axis=1)
        x = encode_boards(
            np.concatenate([m.boards[idx], m.next_boards[idx]]),
            np.concatenate([m.prev_actions[idx], m.next_prev_actions[idx]]),
            cfg.num_values,
            symmetry,
        )
        x_now, x_next = x[: len(idx)], x[len(idx) :]
        action = torch.from_numpy(action)
        legal_next = torch.from_numpy(legal_next)
        with torch.no_grad():
            q_next = self.target_net(x_next)
            if cfg.double_dqn:  # the online network picks a', the target network values it
                best = masked_argmax(self.online(x_next), legal_next)
            else:
                best = masked_argmax(q_next, legal_next)
            v_next = q_next.gather(1, best[:, None]).squeeze(1)
            alive = torch.from_numpy(~m.done[idx]) & legal_next.any(dim=1)
            y = torch.from_numpy(m.reward[idx]) + torch.from_numpy(m.discount[idx]) * torch.where(
                alive, v_next, torch.zeros_like(v_next)
            )
        if cfg.lr_schedule == "linear":  # a function of the step alone, so resuming keeps it
            frac = min(1.0, self.step / max(1, cfg.steps))
            for group in self.optimizer.param_groups:
                group["lr"] = cfg.learning_rate + frac * (cfg.learning_rate_final - cfg.learning_rate)
        q = self.online(x_now).gather(1, action[:, None]).squeeze(1)
        loss = F.mse_loss(q, y) if cfg.loss == "mse" else F.smooth_l1_loss(q, y)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        self.learning_iterations += 1
        if self.learning_iterations % cfg.target_update_every == 0:
            self.target_net.load_state_dict(self.online.state_dict())
        return loss.item()

    # -- evaluation, curves, checkpoints ---------------------------------------------------------------
    def evaluate(self) -> dict:
        seeds = range(VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + self.cfg.eval_games)
        self.online.eval()
        summary = summarize_games(play_greedy_games(self.online, seeds))
        self.online.train()
        entry = {
            "step": self.step,
            "wall_s": round(self.wall_s, 1),
            "cpu_s": round(self.cpu_s, 1),
            "epsilon": epsilon_at(self.cfg, self.learning_iterations),
            "reach": {t: v["rate"] for t, v in summary["reach"].items()},
            "mean_score": summary["mean_score"],
            "mean_moves": summary["mean_moves"],
        }
        self.log["evaluations"].append(entry)
        rate = entry["reach"][str(self.cfg.target)]
        tie_break = sum(entry["reach"].values()) / 100  # more high tiles breaks ties at the goal rate
        if rate + tie_break > self.best_rate:
            self.best_rate = rate + tie_break
            save_weights(self.out, self.online, self.meta(best_at=entry))
        return entry

    def meta(self, **extra) -> dict:
        return {
            "config": dataclasses.asdict(self.cfg),
            "step": self.step,
            "wall_s": round(self.wall_s, 1),
            "command": shlex.join(["baxter2048", *sys.argv[1:]]) if sys.argv else "",
            **extra,
        }

    def plot(self) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
        ev = self.log["evaluations"]
        for t in ("128", "256", "512", "1024"):
            ax1.plot(
                [e["step"] for e in ev], [100 * e["reach"][t] for e in ev], marker="o", label=f"reach {t}"
            )
        ax1.set_xlabel("environment steps")
        ax1.set_ylabel(f"% of {self.cfg.eval_games} validation games (greedy)")
        ax1.set_ylim(0, 100)
        ax1.grid(alpha=0.3)
        ax1.legend()
        eps = self.log["episodes"]
        if eps:
            tiles = np.log2(np.maximum([e["max_tile"] for e in eps], 1))
            k = max(1, min(100, len(tiles) // 10))
            smooth = np.convolve(tiles, np.ones(k) / k, mode="valid")
            ax2.plot([e["step"] for e in eps][k - 1 :], smooth, label=f"{k}-episode mean")
            ticks = range(int(smooth.min()), int(math.ceil(smooth.max())) + 1)
            ax2.set_yticks(list(ticks), [str(2**t) for t in ticks])
        ax2.set_xlabel("environment steps")
        ax2.set_ylabel("training max tile (geometric mean)")
        ax2.grid(alpha=0.3)
        if eps:
            ax2.legend()
        fig.suptitle(f"DQN on 2048: target {self.cfg.target}, seed {self.cfg.seed}")
        fig.tight_layout()
        fig.savefig(self.run_dir / "learning_curve.png", dpi=100)
        plt.close(fig)

    def checkpoint_path(self) -> Path:
        return self.run_dir / "checkpoint.pt"

    def save_checkpoint(self) -> None:
        state = {
            "format": CHECKPOINT_FORMAT,
            "version": 1,
            "config": dataclasses.asdict(self.cfg),
            "architecture": {
                "history": self.cfg.history,
                "num_values": self.cfg.num_values,
                "hidden": self.cfg.hidden_sizes(),
            },
            "online": self.online.state_dict(),
            "target": self.target_net.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "memory": self.memory.state_dict(),
            "rng": self.rng.bit_generator.state,
            "step": self.step,
            "learning_iterations": self.learning_iterations,
            "episode": self.episode,
            "episode_actions": list(self.episode_actions),
            "in_episode": self.game is not None,
            "history_boards": torch.from_numpy(self.history.boards.view(np.int64).copy()),
            "history_actions": torch.from_numpy(self.history.actions.copy()),
            "pending": [
                (torch.from_numpy(b.view(np.int64).copy()), torch.from_numpy(a.copy()), int(act), float(r))
                for b, a, act, r in self.pending
            ],
            "log": json.dumps(self.log),
            "best_rate": self.best_rate,
            "wall_s": self.wall_s,
            "cpu_s": self.cpu_s,
        }
        tmp = self.checkpoint_path().with_name("checkpoint.pt.tmp")
        torch.save(state, tmp)
        tmp.replace(self.checkpoint_path())

    def load_checkpoint(self, path: Path) -> None:
        state = _torch_load(path)
        if state["format"] != CHECKPOINT_FORMAT:
            raise ValueError(f"{path} holds weights only, not a resumable training checkpoint")
        saved = DQNConfig(**state["config"])
        for f in dataclasses.fields(DQNConfig):
            if f.name not in RESUME_MAY_CHANGE and getattr(saved, f.name) != getattr(self.cfg, f.name):
                raise ValueError(
                    f"--resume {path}: it was trained with {f.name}={getattr(saved, f.name)!r}, "
                    f"this run asks for {getattr(self.cfg, f.name)!r}"
                )
        self.online.load_state_dict(state["online"])
        self.target_net.load_state_dict(state["target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.memory.load_state_dict(state["memory"])
        self.rng.bit_generator.state = state["rng"]
        self.step, self.learning_iterations = int(state["step"]), int(state["learning_iterations"])
        self.episode = int(state["episode"])
        self.log, self.best_rate = json.loads(state["log"]), float(state["best_rate"])
        self.wall_s, self.cpu_s = float(state["wall_s"]), float(state.get("cpu_s", 0.0))
        self.history.boards[:] = state["history_boards"].numpy().view(np.uint64)
        self.history.actions[:] = state["history_actions"].numpy()
        self.pending = deque(
            (b.numpy().view(np.uint64).copy(), a.numpy().copy(), act, r) for b, a, act, r in state["pending"]
        )
        self.game = None
        if state["in_episode"]:  # replay the episode's moves: the engine is deterministic under its seed
            self.game = game.Game(self.episode_seed(self.episode))
            for a in state["episode_actions"]:
                self.game.step(a)
            self.episode_actions = list(state["episode_actions"])
            if self.game.bits != int(self.history.boards[0]):
                # Only when the engine's spawn sequence changed since the checkpoint was written (a new
                # build): the interrupted episode cannot be rebuilt, so it is dropped and the next begins.
                print(
                    f"warning: {path}: replaying the interrupted episode did not give the saved board "
                    "(the game engine changed?); it is dropped and training goes on with a new episode",
                    file=sys.stderr,
                )
                self.game, self.episode_actions = None, []
                self.pending.clear()

    # -- the loop --------------------------------------------------------------------------------------
    def run(self, progress: bool = True) -> dict:
        from tqdm import tqdm

        cfg = self.cfg
        bar = tqdm(
            total=cfg.steps,
            initial=self.step,
            disable=not progress,
            unit="step",
            dynamic_ncols=True,
            desc=f"train-dqn target {cfg.target}",
        )
        started = time.perf_counter() - self.wall_s
        cpu_started = time.process_time() - self.cpu_s
        while self.step < cfg.steps:
            self.env_step()
            self.step += 1
            if self.step >= cfg.learning_starts and self.step % cfg.train_every == 0:
                self.loss_sum += self.learn()
                self.loss_count += 1
            bar.update(1)
            if self.step % 1000 == 0:
                self.log["losses"].append(
                    {"step": self.step, "loss": self.loss_sum / max(1, self.loss_count)}
                )
                self.loss_sum, self.loss_count = 0.0, 0
            if self.step % cfg.eval_every == 0 or self.step == cfg.steps:
                self.wall_s = time.perf_counter() - started
                self.cpu_s = time.process_time() - cpu_started
                entry = self.evaluate()
                self.plot()
                bar.set_postfix(
                    eps=f"{entry['epsilon']:.2f}",
                    **{f"r{t}": f"{entry['reach'][t]:.2f}" for t in ("128", "256", "512")},
                )
                with open(self.run_dir / "log.jsonl", "a") as f:
                    f.write(json.dumps(entry) + "\n")
            if self.step % cfg.checkpoint_every == 0 or self.step == cfg.steps:
                self.wall_s = time.perf_counter() - started
                self.cpu_s = time.process_time() - cpu_started
                self.save_checkpoint()
        bar.close()
        self.wall_s = time.perf_counter() - started
        self.cpu_s = time.process_time() - cpu_started
        return {
            "steps": self.step,
            "wall_s": self.wall_s,
            "cpu_s": self.cpu_s,
            "episodes": self.episode + 1,
            "learning_iterations": self.learning_iterations,
            "evaluations": self.log["evaluations"],
            "best_weights": str(self.out),
            "replay_bytes": self.memory.nbytes,
        }


def train(
    cfg: DQNConfig,
    out: Path | str = "runs/dqn/dqn.pt",
    resume: Path | str | None = None,
    progress: bool = True,
) -> dict:
    """Trains a DQN; the weights of its best validation evaluation are written to `out`, a resumable
    checkpoint, log.jsonl and learning_curve.png beside it."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    trainer = Trainer(cfg, out)
    if resume is not None:
        trainer.load_checkpoint(Path(resume))
    return trainer.run(progress=progress)


# --------------------------------------------------------------------------------------------------
# 8. The trained policy for other code: DQNAgent.load().reset(); DQNAgent.act(board) -> action.
# --------------------------------------------------------------------------------------------------
def board_exponents(board) -> np.ndarray:
    """4x4 tile values -> int64[16] exponents; ValueError naming the cell for a value that is no tile."""
    a = np.asarray(board)
    if a.shape not in ((4, 4), (16,)):
        raise ValueError(f"board must have shape (4, 4) or (16,), got {a.shape}")
    if a.dtype.kind not in "iuf":
        raise ValueError(f"board must hold integer tile values, got dtype {a.dtype}")
    flat = a.reshape(16)
    values = flat.astype(np.int64)
    is_tile = (values == flat) & ((values == 0) | ((values >= 2) & (values & (values - 1) == 0)))
    if not is_tile.all():
        i = int(np.flatnonzero(~is_tile)[0])
        raise ValueError(
            f"board cell (row {i // 4}, column {i % 4}) holds {flat[i]!r}: not 0 or a tile 2, 4, 8, ..."
        )
    exps = np.zeros(16, np.int64)
    exps[values > 0] = np.log2(values[values > 0]).round().astype(np.int64)  # exact for powers of two
    return exps


def legal_from_exponents(exps: np.ndarray) -> np.ndarray:
    """bool[4]: the moves that change the board (bitboard fast path; the general slide past 32768)."""
    if exps.max() <= 15:
        bits = int((exps.astype(np.uint64) << (np.arange(16, dtype=np.uint64) * np.uint64(4))).sum())
        return game.legal_mask_bits(np.array([bits], np.uint64))[0]
    values = np.where(exps > 0, np.left_shift(1, exps), 0).reshape(4, 4)
    return np.array([not np.array_equal(game.slide(values, a)[0], values) for a in range(4)])


class DQNAgent:
    """The trained Q-network as a player. It keeps the last two (state, action) pairs of its game itself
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
        h = self.network.history
        self._exponents = np.zeros((h + 1, 16), np.int64)
        self._present = np.zeros(h + 1, np.bool_)
        self._actions = np.full(h, -1, np.int64)

    @torch.no_grad()
    def q_values(self, board) -> np.ndarray:
        """Q-values of the four actions for `board` as the next state of the kept history (no update)."""
        return self._q(board_exponents(board))

    def _q(self, exps: np.ndarray) -> np.ndarray:
        e, present = self._with_current(exps)
        x = encode_exponents(e[None], present[None], self._actions[None], self.network.num_values)
        with torch.no_grad():
            return self.network(x)[0].numpy()

    def _with_current(self, exps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if exps.max() >= self.network.num_values:
            raise ValueError(
                f"board has tile 2^{exps.max()}, beyond the network's largest value "
                f"2^{self.network.num_values - 1}"
            )
        e = np.concatenate([exps[None], self._exponents[:-1]])
        p = np.concatenate([[True], self._present[:-1]])
        return e, p

    def act(self, board) -> int:
        exps = board_exponents(board)
        legal = legal_from_exponents(exps)
        if not legal.any():
            raise ValueError("no legal action: the game is over")
        q = np.where(legal, self._q(exps), -np.inf)
        action = int(np.argmax(q))
        self._exponents, self._present = self._with_current(exps)
        if len(self._actions):
            self._actions[1:] = self._actions[:-1]
            self._actions[0] = action
        return action


# --------------------------------------------------------------------------------------------------
# 9. `baxter2048 train-dqn`.
# --------------------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    for f in dataclasses.fields(DQNConfig):
        flag = "--" + f.name.replace("_", "-")
        helptext = f"{f.metadata.get('help', '')} (default {f.default})"
        if f.type in ("bool", bool):
            parser.add_argument(
                flag, type=_parse_bool, default=f.default, metavar="{true,false}", help=helptext
            )
        else:
            kind = {"int": int, "float": float, "str": str}[
                f.type if isinstance(f.type, str) else f.type.__name__
            ]
            parser.add_argument(
                flag, type=kind, default=f.default, choices=f.metadata.get("choices"), help=helptext
            )
    parser.add_argument(
        "--out",
        default="runs/dqn/dqn.pt",
        help="weights file (best validation evaluation); checkpoint, log, curve go beside it",
    )
    parser.add_argument("--resume", default=None, metavar="CKPT", help="continue from a checkpoint.pt")
    parser.add_argument(
        "--final-eval-games",
        type=int,
        default=1000,
        help="greedy games on unseen seeds 0, 1, ... with the best weights at the end (0: skip)",
    )
    parser.add_argument("--json", default=None, metavar="PATH", help="write the figures as JSON")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (1: the machine is shared)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _parse_bool(text: str) -> bool:
    if text.lower() in ("1", "true", "yes", "on"):
        return True
    if text.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {text!r}")


def run(args: argparse.Namespace) -> int:
    torch.set_num_threads(args.threads)
    cfg = DQNConfig(**{f.name: getattr(args, f.name) for f in dataclasses.fields(DQNConfig)})
    try:
        result = train(cfg, args.out, args.resume, progress=not args.no_progress)
    except (ValueError, FileNotFoundError) as exc:
        print(f"baxter2048 train-dqn: {exc}", file=sys.stderr)
        return 2
    print(
        f"trained {result['steps']} steps in {result['wall_s'] / 60:.1f} min "
        f"({result['cpu_s'] / 60:.1f} CPU min); best weights: {args.out}"
    )
    if args.final_eval_games > 0:
        agent = DQNAgent.load(args.out)
        t0 = time.perf_counter()
        final = summarize_games(play_greedy_games(agent.network, range(args.final_eval_games)))
        final["eval_wall_s"] = time.perf_counter() - t0
        final["seeds"] = f"0..{args.final_eval_games - 1} (never used in training)"
        result["final_evaluation"] = final
        for t in ("128", "256", "512", "1024"):
            r = final["reach"][t]
            print(
                f"reach {t:>4}: {100 * r['rate']:6.2f} %  (95 % CI {100 * r['ci95'][0]:.2f}-"
                f"{100 * r['ci95'][1]:.2f}) over {final['games']} games"
            )
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0
