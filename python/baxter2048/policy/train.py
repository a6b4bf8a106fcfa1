"""Deep Q-learning for 2048, after the paper (Yoon, Kim, Choi), trained on the C++ engine. Read top to
bottom, like CleanRL's dqn.py:

  1. the hyperparameters: every one a named field of DQNConfig (a `train-dqn --flag`), the paper's
     value as its default where the paper gives one;
  2. exploration: epsilon-greedy with illegal moves masked (they are never executed);
  3. the Trainer: environment steps into the replay memory (`replay`), rewarded by `reward`, one
     learning iteration a step; greedy validation (`greedy`), the learning curve (`curves`), resumable
     checkpoints (`checkpoint`). Two loops run this one algorithm:
     - batch (the default): num_envs games stepped in one call of the C++ engine (`collect`), their
       moves from one forward pass; then a learning iteration for each of those steps, the target
       network's values of all their next states from one forward pass (it changes only at its copies),
       the first layer read at the input's ones (network.OneHotQNetwork), the forward and backward pass
       written out (`backprop`), denormal floats flushed to zero (`denormals_flushed`);
     - single: one game, one step and one dense learning iteration at a time (the loop before the
       batch loop: `bench dqn`'s baseline);
  4. train(): the whole run.
What the network reads is `encoding`, the network and its files `network`, the trained player `agent`;
the command line is `train_cli`.

Seeds. Training games use seeds >= 2**40 (TRAIN_SEED_BASE), the periodic validation games seeds
from 2**39 (VALIDATION_SEED_BASE); every seed below 2**39 is therefore unseen by training and free for
test evaluation (`evaluate --agent dqn`, and train-dqn's final evaluation, use 0, 1, 2, ...).
"""

from __future__ import annotations

import dataclasses
import json
import shlex
import sys
import time
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from tqdm import tqdm

from baxter2048 import game
from baxter2048.policy import checkpoint
from baxter2048.policy.backprop import LearningStep
from baxter2048.policy.collect import BatchCollector
from baxter2048.policy.curves import plot_learning_curve
from baxter2048.policy.encoding import ACTION_IMAGE, History, active_inputs, encode_boards
from baxter2048.policy.greedy import play_greedy_games, summarize_games
from baxter2048.policy.network import OneHotQNetwork, QNetwork, masked_argmax, save_weights
from baxter2048.policy.replay import ReplayMemory
from baxter2048.policy.reward import step_reward

TRAIN_SEED_BASE = 2**40
VALIDATION_SEED_BASE = 2**39
# Settings a resumed run may change: they decide how long it runs and how it is watched, not what it learns.
RESUME_MAY_CHANGE = {"steps", "eval_every", "eval_games", "checkpoint_every"}


# --------------------------------------------------------------------------------------------------
# 1. Hyperparameters. Every one is a named argument; the default is the paper's value where the paper
#    gives one. Where it gives none, the help says what was chosen and why.
# --------------------------------------------------------------------------------------------------
def _arg(default, help_text: str, choices=None):
    return field(default=default, metadata={"help": help_text, **({"choices": choices} if choices else {})})


@dataclass
class DQNConfig:
    # run
    steps: int = _arg(
        300_000, "environment steps (one learning iteration each after learning_starts); paper: not given"
    )
    seed: int = _arg(0, "seeds network init, exploration and training games")
    target: int = _arg(256, "goal tile: reaching it gives goal_reward")
    # the paper's input and network
    history: int = _arg(2, "previous (state, action) pairs in the input (paper: 2)")
    num_values: int = _arg(17, "one-hot values a cell: 0, 2 .. 2^(n-1) (paper: 12, up to 2048; 17 reaches 65536)")
    hidden: str = _arg("500,500,500", "hidden layer widths (paper: 3 x 500 ReLU)")
    # the paper's exploration, memory and learning
    epsilon_start: float = _arg(1.0, "paper: 1.0")
    epsilon_end: float = _arg(0.05, "paper: 0.05")
    epsilon_decay_every: int = _arg(2000, "learning iterations per epsilon step (paper: 2,000)")
    epsilon_decay_step: float = _arg(
        0.05, "epsilon decrement per step (paper: not given; 0.05 reaches 0.05 after 38,000)"
    )
    replay_size: int = _arg(30_000, "replay memory size (paper: 30,000)")
    replay_replacement: str = _arg(
        "random",
        "when full, overwrite a 'random' entry (paper: 'one of the existing entries is replaced') or the oldest "
        "('fifo')",
        ("random", "fifo"),
    )
    batch_size: int = _arg(16, "minibatch (paper: 16)")
    learning_starts: int = _arg(1000, "steps of play before the first learning iteration (paper: not given)")
    train_every: int = _arg(
        1, "environment steps per learning iteration (paper: 1, a backward step after every action)"
    )
    target_update_every: int = _arg(1000, "learning iterations between target network copies (paper: 'periodically')")
    gamma: float = _arg(0.95, "discount (paper: not given)")
    learning_rate: float = _arg(1e-4, "Adam step size (paper: Adam, rate not given)")
    loss: str = _arg("mse", "TD loss: 'mse' (the paper's squared error) or 'huber'", ("mse", "huber"))
    # the paper's reward: the goal tile, plus heuristic shaping far below it
    goal_reward: float = _arg(1.0, "reward when the goal tile first appears")
    stop_at_goal: bool = _arg(True, "the training episode ends at the goal tile (a won game, as in the paper)")
    shaping: str = _arg(
        "state",
        "heuristic shaping: 'state' (scale x weighted heuristics of the new state, the paper's), "
        "'potential' (scale x (gamma*phi(s') - phi(s)), policy-invariant), or 'none'",
        ("state", "potential", "none"),
    )
    shaping_scale: float = _arg(0.01, "scale of the heuristic reward: far below goal_reward")
    w_monotonicity: float = _arg(1.0, "heuristic weight (classic AI's 1.0)")
    w_smoothness: float = _arg(0.1, "heuristic weight (classic AI's 0.1)")
    w_free_tiles: float = _arg(2.7, "weight of log(free tiles + 1) (classic 2.7)")
    w_max_value: float = _arg(1.0, "weight of the max exponent (classic AI's 1.0)")
    # beyond the paper (each off by default, each measured in MODELS.md)
    double_dqn: bool = _arg(False, "double DQN target (van Hasselt et al. 2016)")
    n_step: int = _arg(1, "n-step returns (1 = the paper's one-step target)")
    score_reward: float = _arg(0.0, "better shaping: + this x (merge gain / goal tile) a step")
    loss_penalty: float = _arg(0.0, "better shaping: - this when the game is lost")
    lr_schedule: str = _arg(
        "constant",
        "'constant' Adam rate, or 'linear': from --learning-rate at step 0 down to "
        "--learning-rate-final at --steps (the later, smaller steps stop the policy drifting)",
        ("constant", "linear"),
    )
    learning_rate_final: float = _arg(1e-5, "the Adam rate at the last step with --lr-schedule linear")
    symmetry_augment: bool = _arg(
        False,
        "learn each sampled transition through a random one of the board's 8 symmetries "
        "(rotations and reflections, actions mapped with them; the rules are invariant under them)",
    )
    # engineering
    loop: str = _arg(
        "batch",
        "'batch': --num-envs games stepped in one engine call, their moves from one forward pass, then their "
        "learning iterations with the target values from one pass; 'single': one game and one step at a time "
        "(the loop before; the same algorithm, a different order of the same episodes' steps)",
        ("batch", "single"),
    )
    num_envs: int = _arg(8, "games the batch loop plays together")
    fused_adam: bool = _arg(True, "torch's fused CPU Adam (same maths, ~6x faster step; see benchmarks/bench_dqn.py)")
    eval_every: int = _arg(25_000, "steps between greedy validation evaluations")
    eval_games: int = _arg(200, "validation games (seeds from 2**39) an evaluation")
    checkpoint_every: int = _arg(25_000, "steps between resumable checkpoints")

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
        if self.loop not in ("batch", "single"):
            raise ValueError(f"loop must be 'batch' or 'single', got {self.loop!r}")
        if not self.learning_rate_final > 0:
            raise ValueError(f"learning_rate_final must be > 0, got {self.learning_rate_final}")
        if self.target < 4 or self.target & (self.target - 1):
            raise ValueError(f"target must be a tile value (a power of two >= 4), got {self.target}")
        if self.target > game.MAX_BITBOARD_TILE:
            raise ValueError(f"target {self.target} is above the engine's largest tile {game.MAX_BITBOARD_TILE}")
        for name in ("steps", "replay_size", "batch_size", "epsilon_decay_every", "target_update_every",
                     "train_every", "n_step", "eval_every", "eval_games", "checkpoint_every", "num_envs"):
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
# 2. Exploration: epsilon from 1.0 down to 0.05 in steps, every 2,000 learning iterations.
# --------------------------------------------------------------------------------------------------
def epsilon_at(cfg: DQNConfig, learning_iterations: int) -> float:
    stages = learning_iterations // cfg.epsilon_decay_every
    return max(cfg.epsilon_end, cfg.epsilon_start - stages * cfg.epsilon_decay_step)


def value_of_best(picks: torch.Tensor, values: torch.Tensor, legal: torch.Tensor) -> torch.Tensor:
    """values at each row's best legal action by picks (the target network's values: plain DQN; the
    online network's picks: double DQN)."""
    return values.gather(1, masked_argmax(picks, legal)[:, None]).squeeze(1)


@contextmanager
def denormals_flushed():
    """Float results below 2^-126 (1.2e-38) made 0, and such inputs read as 0, as the CPU's flush-to-zero
    does, for the batch loop's steps (then back to IEEE gradual underflow). Adam's first moment of a weight
    whose gradient stays 0 decays into that range, where every operation on it is many times slower; the
    update it then makes (under 1e-4 x 1e-38 / 1e-8 = 1e-34) is below the rounding of any weight, so the
    weights are the same (tests/python/test_dqn_backprop.py)."""
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


# --------------------------------------------------------------------------------------------------
# 3. The trainer.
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
        self.evaluated = self.online  # the online network as a QNetwork: what is evaluated and saved
        if cfg.loop == "batch":  # the same networks, their first layer read at the input's ones
            self.online, self.target_net = OneHotQNetwork(self.online), OneHotQNetwork(self.target_net)
        self.optimizer = torch.optim.Adam(
            self.online.parameters(), lr=cfg.learning_rate, fused=bool(cfg.fused_adam) or None
        )
        # the batch loop's learning iteration by hand: forward, backward and Adam a layer at a time
        self.learning_step = LearningStep(self.online, self.optimizer, cfg.loss) if cfg.loop == "batch" else None
        self.memory = ReplayMemory(cfg.replay_size, cfg.history, self.rng, cfg.replay_replacement)
        self.step = 0
        self.learning_iterations = 0
        self.collector = BatchCollector(cfg, self.memory, self.episode_seed) if cfg.loop == "batch" else None
        # the single loop's one game
        self.episode = -1
        self.episode_actions: list[int] = []
        self.pending: deque = deque()  # the last n (input, action, reward) of this episode, for n-step
        self.history = History(1, cfg.history)  # the one game being played
        self.game: game.Game | None = None
        self.log: dict = {"evaluations": [], "episodes": [], "losses": []}
        self.best_rate = -1.0
        self.loss_sum, self.loss_count = 0.0, 0
        self.wall_s = 0.0
        self.cpu_s = 0.0  # this process's CPU time: the machine is shared, so wall time overstates the cost

    def episode_seed(self, episode: int) -> int:
        return TRAIN_SEED_BASE + self.cfg.seed * 10_000_000 + episode

    # -- the batch loop: acting, stepping, learning ----------------------------------------------------
    @torch.no_grad()
    def choose_actions(self, m: int) -> np.ndarray:
        """Epsilon-greedy moves of games 0..m-1 (illegal moves masked), the greedy ones from one pass."""
        c = self.collector
        legal = c.legal[:m]
        explore = self.rng.random(m) < epsilon_at(self.cfg, self.learning_iterations)
        nth = self.rng.integers(legal.sum(axis=1))  # a uniform choice among each game's legal moves
        actions = np.argmax(legal.cumsum(axis=1) > nth[:, None], axis=1)
        if not explore.all():
            x = active_inputs(c.history.states[:m], c.history.actions[:m], self.cfg.num_values)
            greedy = masked_argmax(self.online(x), torch.from_numpy(legal)).numpy()
            actions = np.where(explore, actions, greedy)
        return actions

    def batch_steps(self) -> None:
        """num_envs environment steps in one engine call (fewer where a log, an evaluation or a checkpoint
        falls sooner), then the learning iterations the single loop makes at those steps."""
        cfg, first = self.cfg, self.step
        everies = (1000, cfg.eval_every, cfg.checkpoint_every)
        m = min(cfg.num_envs, cfg.steps - first, *(every - first % every for every in everies))
        with denormals_flushed():
            self.collector.step(self.choose_actions(m), first, self.log["episodes"])
            self.step += m
            at = [s for s in range(first + 1, first + m + 1) if s >= cfg.learning_starts and s % cfg.train_every == 0]
            while at:  # the target network changes only at its copies: between two, its values come from one pass
                to_copy = cfg.target_update_every - self.learning_iterations % cfg.target_update_every
                for loss in self.learn_iterations(at[:to_copy]):
                    self.loss_sum += loss
                    self.loss_count += 1
                at = at[to_copy:]

    def learn_iterations(self, at_steps: list[int]) -> list[float]:
        """learn() for each of these steps, in order, with no target copy in between: every minibatch
        drawn first, the target network's values of all their next states from one forward pass."""
        cfg, m, b = self.cfg, self.memory, self.cfg.batch_size
        idx = m.sample(b * len(at_steps))
        action, legal_next = m.action[idx].astype(np.int64), m.next_legal[idx]
        symmetry = None
        if cfg.symmetry_augment:  # one symmetry a transition: its state, next state, actions and mask
            symmetry = self.rng.integers(8, size=len(idx))
            action = ACTION_IMAGE[symmetry, action]
            legal_next = np.take_along_axis(legal_next, np.argsort(ACTION_IMAGE[symmetry], axis=1), axis=1)
        x_now = active_inputs(m.boards[idx], m.prev_actions[idx], cfg.num_values, symmetry)
        x_next = active_inputs(m.next_boards[idx], m.next_prev_actions[idx], cfg.num_values, symmetry)
        action, legal_next = torch.from_numpy(action), torch.from_numpy(legal_next)
        alive = torch.from_numpy(~m.done[idx]) & legal_next.any(dim=1)
        reward, discount = torch.from_numpy(m.reward[idx]), torch.from_numpy(m.discount[idx])
        with torch.no_grad():
            q_next = self.target_net(x_next)
            y = reward + discount * torch.where(alive, value_of_best(q_next, q_next, legal_next), 0.0)
        losses = []
        for j, step in enumerate(at_steps):
            rows = slice(j * b, (j + 1) * b)
            if cfg.double_dqn:  # the online network picks a', the target network values it
                with torch.no_grad():
                    picks = self.online(x_next.block(j * b, (j + 1) * b))
                    v_next = value_of_best(picks, q_next[rows], legal_next[rows])
                    y[rows] = reward[rows] + discount[rows] * torch.where(alive[rows], v_next, 0.0)
            self.set_learning_rate(step)
            losses.append(self.learning_step(x_now.block(j * b, (j + 1) * b), action[rows], y[rows]))
            self.learning_iterations += 1
        if self.learning_iterations % cfg.target_update_every == 0:
            self.target_net.load_state_dict(self.online.state_dict())
        return losses

    def set_learning_rate(self, step: int) -> None:
        if self.cfg.lr_schedule == "linear":  # a function of the step alone, so resuming keeps it
            cfg, frac = self.cfg, min(1.0, step / max(1, self.cfg.steps))
            for group in self.optimizer.param_groups:
                group["lr"] = cfg.learning_rate + frac * (cfg.learning_rate_final - cfg.learning_rate)

    # -- the single loop -------------------------------------------------------------------------------
    def new_episode(self) -> None:
        self.episode += 1
        self.game = game.Game(self.episode_seed(self.episode))
        self.episode_actions = []
        self.pending.clear()
        self.history.start(self.game.bits)

    @torch.no_grad()
    def choose_action(self, legal: np.ndarray) -> int:
        epsilon = epsilon_at(self.cfg, self.learning_iterations)
        if self.rng.random() < epsilon:
            choices = np.flatnonzero(legal)
            return int(choices[self.rng.integers(len(choices))])
        x = encode_boards(self.history.states, self.history.actions, self.cfg.num_values)
        return int(masked_argmax(self.online(x), torch.from_numpy(legal[None]))[0])

    def env_step(self) -> None:
        cfg = self.cfg
        if self.game is None:
            self.new_episode()
        bits = self.game.bits
        legal = game.legal_mask_bits(np.array([bits], np.uint64))[0]
        action = self.choose_action(legal)
        before_boards, before_actions = self.history.states[0].copy(), self.history.actions[0].copy()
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
            g = self.game
            self.log["episodes"].append({"step": self.step + 1, "max_tile": g.max_tile, "moves": g.moves,
                                         "score": g.score})
            self.game = None

    def store_oldest_pending(self, next_legal: np.ndarray, terminal: bool) -> None:
        ret, discount = 0.0, 1.0
        for *_, r in self.pending:
            ret += discount * r
            discount *= self.cfg.gamma
        boards, actions, action, _ = self.pending.popleft()
        self.memory.add(boards, actions, action, ret, self.history.states[0], self.history.actions[0],
                        next_legal, terminal, discount)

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
        self.set_learning_rate(self.step)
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
        """Greedy validation games; the best weights so far (by the goal's reach rate) go to `out`."""
        seeds = range(VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + self.cfg.eval_games)
        net = self.online.copy_to(self.evaluated) if self.collector else self.online
        net.eval()
        summary = summarize_games(play_greedy_games(net, seeds))
        net.train()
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
            save_weights(self.out, net, self.meta(best_at=entry))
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
        plot_learning_curve(self.log, self.run_dir / "learning_curve.png", eval_games=self.cfg.eval_games,
                            title=f"DQN on 2048: target {self.cfg.target}, seed {self.cfg.seed}")

    def checkpoint_path(self) -> Path:
        return self.run_dir / "checkpoint.pt"

    def save_checkpoint(self) -> None:
        checkpoint.save(self, self.checkpoint_path())

    def load_checkpoint(self, path: Path) -> None:
        state = checkpoint.read(path)
        saved = DQNConfig(**{"loop": "single", **state["config"]})  # older checkpoints: the single loop's
        for f in dataclasses.fields(DQNConfig):
            if f.name not in RESUME_MAY_CHANGE and getattr(saved, f.name) != getattr(self.cfg, f.name):
                raise ValueError(
                    f"--resume {path}: it was trained with {f.name}={getattr(saved, f.name)!r}, "
                    f"this run asks for {getattr(self.cfg, f.name)!r}"
                )
        checkpoint.restore(self, state, path)

    # -- the loop --------------------------------------------------------------------------------------
    def run(self, progress: bool = True) -> dict:
        cfg = self.cfg
        bar = tqdm(total=cfg.steps, initial=self.step, disable=not progress, unit="step", dynamic_ncols=True,
                   desc=f"train-dqn target {cfg.target}")
        started = time.perf_counter() - self.wall_s
        cpu_started = time.process_time() - self.cpu_s
        while self.step < cfg.steps:
            before = self.step
            if self.collector:
                self.batch_steps()
            else:
                self.env_step()
                self.step += 1
                if self.step >= cfg.learning_starts and self.step % cfg.train_every == 0:
                    self.loss_sum += self.learn()
                    self.loss_count += 1
            bar.update(self.step - before)
            if self.step % 1000 == 0:
                self.log["losses"].append({"step": self.step, "loss": self.loss_sum / max(1, self.loss_count)})
                self.loss_sum, self.loss_count = 0.0, 0
            if self.step % cfg.eval_every == 0 or self.step == cfg.steps:
                self.wall_s = time.perf_counter() - started
                self.cpu_s = time.process_time() - cpu_started
                entry = self.evaluate()
                self.plot()
                bar.set_postfix(
                    eps=f"{entry['epsilon']:.2f}",
                    **{f"r{t}": f"{entry['reach'][t]:.2f}" for t in ("128", "256", "512")},
                    refresh=False,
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
            "episodes": self.collector.episodes_started if self.collector else self.episode + 1,
            "learning_iterations": self.learning_iterations,
            "evaluations": self.log["evaluations"],
            "best_weights": str(self.out),
            "replay_bytes": self.memory.nbytes,
        }


# --------------------------------------------------------------------------------------------------
# 4. The whole run.
# --------------------------------------------------------------------------------------------------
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
