"""DQN speed: policy decisions per second (batch of one, CPU) and training steps per second, each with a
baseline measured in the same run.

  baxter2048 bench dqn [--quick] [--json PATH]
  .venv/bin/python benchmarks/bench_dqn.py [--weights PATH] [--quick] [--json PATH]

- decisions/s of DQNAgent.act (validation, legality, bitmap, forward, masking, history) against the
  same network fed by a naive bitmap (Python loops over cells and values, then torch.tensor) — the
  "un-optimised encoding" baseline — and against the raw forward pass alone (the ceiling);
- training steps/s (environment step + replay + one learning iteration a step, the paper's ratio) of
  the shipped recipe (MODELS.md's train-dqn command) in the batch loop (train-dqn's default: 8 games
  stepped in one engine call, the learning iteration's forward and backward written out, denormals
  flushed to zero; see policy/train.py and policy/backprop.py) against the single loop (one game, one
  step at a time, autograd: the loop before), measured in alternating blocks of the same run; then, in
  the batch loop,
  torch's fused CPU Adam against the default (for-loop) Adam, and what --symmetry-augment with
  --double-dqn costs on top of the paper's defaults.
Timings use one torch thread, as training does, and this process's CPU time (time.process_time), so
that they mean the same on a machine shared with other jobs; blocks alternate so that both loops see
the same load.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from baxter2048 import game
from baxter2048.policy.agent import DQNAgent
from baxter2048.policy.encoding import encode_exponents
from baxter2048.policy.network import QNetwork
from baxter2048.policy.replay import ReplayMemory
from baxter2048.policy.train import DQNConfig, Trainer


def boards_from_play(n: int, seed: int = 0) -> list[np.ndarray]:
    """Realistic boards: positions from greedy DQN-free random play."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        g = game.Game(int(rng.integers(2**31)))
        while not g.over and len(out) < n:
            out.append(g.board.copy())
            legal = g.legal_actions()
            g.step(legal[rng.integers(len(legal))])
    return out


def per_second(fn, items, seconds: float) -> float:
    """Calls fn on items cyclically for about `seconds` of CPU time; returns calls per CPU second."""
    for x in items[:50]:  # warm-up
        fn(x)
    n, start = 0, time.process_time()
    while True:
        for x in items:
            fn(x)
        n += len(items)
        elapsed = time.process_time() - start
        if elapsed >= seconds:
            return n / elapsed


def naive_act(network: QNetwork, board: np.ndarray) -> int:
    """The baseline: the same decision with a straightforward Python bitmap (no history kept)."""
    bitmap = []
    for state in range(network.history + 1):
        for v in range(network.num_values):
            for r in range(4):
                for c in range(4):
                    value = int(board[r][c])
                    exponent = value.bit_length() - 1 if value else 0
                    bitmap.append(1.0 if state == 0 and exponent == v else 0.0)
    bitmap += [0.0] * (4 * network.history)
    with torch.no_grad():
        q = network(torch.tensor([bitmap]))[0]
    legal = [not np.array_equal(game.slide(board, a)[0], board) for a in range(4)]
    return max((a for a in range(4) if legal[a]), key=lambda a: float(q[a]))


# The shipped weights' training options (MODELS.md: baxter2048 train-dqn --steps 600000 ... --target 512
# --score-reward 1.0 --loss-penalty 1.0 --symmetry-augment true --lr-schedule linear --learning-rate-final 1e-5).
RECIPE = dict(steps=600_000, target=512, score_reward=1.0, loss_penalty=1.0, symmetry_augment=True,
              lr_schedule="linear", learning_rate_final=1e-5)


def training_trainer(tmp: str, **options) -> Trainer:
    """A Trainer once learning has started, epsilon at its floor (so the policy's forward pass runs at
    nearly every step, as in most of a run), no evaluations or checkpoints in the way."""
    options = {"steps": 10**7, **options}
    cfg = DQNConfig(learning_starts=500, eval_every=10**9, checkpoint_every=10**9, eval_games=1, **options)
    trainer = Trainer(cfg, Path(tmp) / "dqn.pt")  # writes nothing: no evaluation, no checkpoint
    trainer.learning_iterations = 10**6  # epsilon floor
    advance(trainer, 504)  # fill the memory
    return trainer


def advance(trainer: Trainer, steps: int) -> None:
    """`steps` environment steps of the trainer's own loop, each with its learning iteration."""
    end = trainer.step + steps
    while trainer.step < end:
        if trainer.collector:
            trainer.batch_steps()
        else:
            trainer.env_step()
            trainer.step += 1
            if trainer.step >= trainer.cfg.learning_starts:
                trainer.loss_sum += trainer.learn()


def training_steps_per_second(trainers: dict[str, Trainer], steps: int, rounds: int) -> dict[str, list[float]]:
    """Steps per CPU second of each trainer's loop in `rounds` alternating blocks of `steps` steps (the
    single loop's blocks a third as long: it is slower); the rate of each block, by name."""
    rates: dict[str, list[float]] = {name: [] for name in trainers}
    for _ in range(rounds):
        for name, trainer in trainers.items():
            n = steps if trainer.collector else max(8, steps // 3)
            start = time.process_time()
            advance(trainer, n)
            rates[name].append(n / (time.process_time() - start))
    return rates


def run_benchmark(quick: bool = False, weights: str | None = None, seed: int = 0) -> dict:
    seconds, block, rounds = (0.5, 96, 2) if quick else (3.0, 240, 8)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        agent = DQNAgent.load(weights)
        boards = boards_from_play(500, seed)
        act = per_second(agent.act, boards, seconds)
        naive = per_second(lambda b: naive_act(agent.network, b), boards, seconds)
        x = encode_exponents(
            np.zeros((1, 3, 16), np.int64), np.ones((1, 3), bool), np.zeros((1, 2), np.int64)
        )
        with torch.no_grad():
            forward = per_second(lambda _: agent.network(x), list(range(200)), seconds)
        with tempfile.TemporaryDirectory() as tmp:
            loops = training_steps_per_second(
                {"new": training_trainer(tmp, **RECIPE), "old": training_trainer(tmp, loop="single", **RECIPE)},
                block, rounds,
            )
            options = training_steps_per_second(
                {
                    "fused": training_trainer(tmp),
                    "plain": training_trainer(tmp, fused_adam=False),
                    "symmetric": training_trainer(tmp, symmetry_augment=True, double_dqn=True),
                },
                block, max(1, rounds // 4),
            )
    finally:
        torch.set_num_threads(threads)
    new, old = (statistics.median(loops[k]) for k in ("new", "old"))
    fused, plain, symmetric = (statistics.median(options[k]) for k in ("fused", "plain", "symmetric"))
    memory = ReplayMemory(30_000, 2, np.random.default_rng(0))
    return {
        "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
        "timing": "CPU seconds of this process, one torch thread; training rates: medians of alternating blocks",
        "train_loop_options": " ".join(f"--{k.replace('_', '-')} {v}" for k, v in RECIPE.items()),
        "train_steps_per_s_new_loop": new,
        "train_steps_per_s_old_loop": old,
        "ratio_new_vs_old_loop": new / old,
        "ratio_new_vs_old_loop_per_round": [n / o for n, o in zip(loops["new"], loops["old"], strict=True)],
        "ms_per_step_new_loop": 1e3 / new,
        "ms_per_step_old_loop": 1e3 / old,
        "decisions_per_s": act,
        "decisions_per_s_naive_encoding": naive,
        "ratio_vs_naive": act / naive,
        "forward_only_per_s": forward,
        "train_steps_per_s_fused_adam": fused,
        "train_steps_per_s_default_adam": plain,
        "ratio_fused_vs_default_adam": fused / plain,
        "train_steps_per_s_symmetry_double_dqn": symmetric,
        "ratio_symmetry_double_dqn_vs_plain": symmetric / fused,
        "replay_memory_30000_bytes": memory.nbytes,
    }


def format_result(r: dict) -> str:
    return "\n".join(
        [
            f"DQN decisions/s (DQNAgent.act, batch 1, CPU): {r['decisions_per_s']:9.0f}",
            f"  baseline, naive Python bitmap:              {r['decisions_per_s_naive_encoding']:9.0f}"
            f"   ratio {r['ratio_vs_naive']:.2f}x",
            f"  forward pass alone (ceiling):               {r['forward_only_per_s']:9.0f}",
            f"training steps/s, shipped recipe, batch loop: {r['train_steps_per_s_new_loop']:9.1f}"
            f"   ({r['ms_per_step_new_loop']:.2f} ms a step; the single loop's {r['ms_per_step_old_loop']:.2f})",
            f"  baseline, the single loop (the loop before): {r['train_steps_per_s_old_loop']:8.1f}"
            f"   ratio {r['ratio_new_vs_old_loop']:.2f}x (per round: "
            + ", ".join(f"{x:.2f}" for x in r["ratio_new_vs_old_loop_per_round"]) + ")",
            f"training steps/s, paper's defaults, fused Adam: {r['train_steps_per_s_fused_adam']:7.1f}",
            f"  baseline, default Adam:                     {r['train_steps_per_s_default_adam']:9.1f}"
            f"   ratio {r['ratio_fused_vs_default_adam']:.2f}x",
            f"  with --symmetry-augment --double-dqn:      {r['train_steps_per_s_symmetry_double_dqn']:9.1f}"
            f"   ratio {r['ratio_symmetry_double_dqn_vs_plain']:.2f}x",
            f"replay memory, 30,000 transitions:            {r['replay_memory_30000_bytes'] / 2**20:9.2f} MiB",
            f"({r['timing']})",
        ]
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--weights", default=None, help="weights file (default: the shipped assets/dqn.pt)")
    parser.add_argument("--quick", action="store_true", help="shorter measurements")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", default=None, metavar="PATH")
    args = parser.parse_args(argv)
    result = run_benchmark(args.quick, args.weights, args.seed)
    print(format_result(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
