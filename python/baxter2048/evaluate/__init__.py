"""`baxter2048 evaluate`: play many games with one agent and report how often each tile is reached
(the paper's Table I) and how many moves it took (Table II). Game i uses seed S + i, so any game can
be replayed alone.

- `engine`: the games on the game engine alone (`evaluate(...)` -> summary);
- `robot`: the same games on the simulated robot, beside the engine's;
- `records`: `GameRecord`, one game of either, and the --records JSONL file.
"""

from __future__ import annotations

import json
import os

from baxter2048.evaluate.engine import evaluate
from baxter2048.evaluate.records import GameRecord
from baxter2048.stats import format_table

__all__ = ["GameRecord", "add_arguments", "evaluate", "run"]


def add_arguments(p) -> None:
    p.add_argument("--agent", default="random",
                   help="random | expectimax (the <= 5 ms setting) | expectimax:deep | dqn (the shipped weights) | "
                        "dqn:PATH (other weights, e.g. a train-dqn output)")
    p.add_argument("--games", type=int, default=100)
    p.add_argument("--seed", type=int, default=1_000_000, help="game i uses seed SEED + i")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--max-moves", type=int, default=-1, help="stop a game after this many moves (-1: never)")
    p.add_argument("--robot", action="store_true", help="play on the simulated robot (the end-to-end loop)")
    p.add_argument("--json", metavar="PATH", help="write the figures as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--records", metavar="PATH", help="append each finished game's record to this JSONL file")
    from baxter2048.play import add_reality_arguments

    add_reality_arguments(p)  # robot games: game i's world is drawn from REALITY_SEED + i (default: its own seed)


def run(args) -> int:
    if args.robot:
        from baxter2048.evaluate import robot  # MuJoCo, the renderer and torch: only for robot games

        out = robot.evaluate(args.agent, args.games, args.seed, args.workers, args.max_moves,
                             progress=not args.quiet, records_path=args.records, reality=args.reality,
                             reality_seed=args.reality_seed)
        text = robot.format_table(out)
    else:
        out = evaluate(args.agent, args.games, args.seed, args.workers, args.max_moves, progress=not args.quiet,
                       records_path=args.records)
        text = format_table(out)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0
