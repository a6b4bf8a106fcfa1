"""`baxter2048 evaluate`: play many games with one agent and report how often each tile is reached
(the paper's Table I) and how many moves it took (Table II). Game i uses seed S + i, so any game can
be replayed alone.

- `engine`: the games on the game engine alone (`evaluate(...)` -> summary);
- `robot`: the same games on the simulated robot, beside the engine's;
- `records`: `GameRecord`, one game of either, and the --records JSONL file (what made each line,
  resuming a run from it);
- `executor`: the games on workers (a local process pool that survives its workers, or Ray);
- `runner`: an evaluation's games through the executor, kept in --records as they end.
"""

from __future__ import annotations

import json
import os
import sys

from baxter2048.evaluate import executor
from baxter2048.evaluate.engine import evaluate
from baxter2048.evaluate.records import GameRecord, check_output_path
from baxter2048.evaluate.runner import check_run
from baxter2048.stats import format_table

__all__ = ["GameRecord", "add_arguments", "evaluate", "run"]


def add_arguments(p) -> None:
    from baxter2048.play import add_faults_argument, add_reality_arguments, max_moves_limit, seed_number, whole_number

    p.add_argument("--agent", default="random",
                   help="random | expectimax (the <= 5 ms setting) | expectimax:deep | dqn (the shipped weights) | "
                        "dqn:PATH (other weights, e.g. a train-dqn output)")
    p.add_argument("--games", type=whole_number(1), default=100)
    p.add_argument("--seed", type=seed_number, default=1_000_000, help="game i uses seed SEED + i")
    p.add_argument("--workers", type=whole_number(1), default=executor.local_cpus(),
                   help="worker processes (local: at most this machine's CPUs)")
    p.add_argument("--max-moves", type=max_moves_limit, default=-1,
                   help="stop a game after this many moves (-1: never)")
    p.add_argument("--robot", action="store_true", help="play on the simulated robot (the end-to-end loop)")
    p.add_argument("--json", metavar="PATH", help="write the figures as JSON (always, with \"complete\": false and "
                   "the missing seeds when games did not come back)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--records", metavar="PATH", help="append each finished game's record to this JSONL file; a rerun "
                   "with the same options plays only the games not yet in it")
    p.add_argument("--backend", choices=executor.BACKENDS, default="local",
                   help="local: processes on this machine; ray: a Ray cluster (pip install 'baxter2048[ray]')")
    p.add_argument("--address", metavar="ADDR", help="--backend ray: the cluster's address (default: Ray's own)")
    add_reality_arguments(p)  # robot games: game i's world is drawn from REALITY_SEED + i (default: its own seed)
    add_faults_argument(p)


def check_arguments(args) -> None:
    """What evaluate can check before any game (ValueError saying what): the options that go together
    and the output paths."""
    if not args.robot:
        for option, value, unset in (("--faults", args.faults, 0.0), ("--reality", args.reality, "ideal"),
                                     ("--reality-seed", args.reality_seed, None)):
            if value != unset:
                raise ValueError(f"{option} is for robot games: add --robot")
    if args.address is not None and args.backend != "ray":
        raise ValueError("--address is the Ray cluster's: add --backend ray")
    check_run(args.games, args.max_moves, args.seed)
    check_output_path(args.json, "--json")
    check_output_path(args.records, "--records")
    if args.json and args.records and os.path.realpath(args.json) == os.path.realpath(args.records):
        raise ValueError(f"--json and --records are the same file ({args.json}): the figures would overwrite the "
                         "records")
    if args.backend == "local":
        args.workers = executor.check_workers(args.workers)


def run(args) -> int:
    try:
        check_arguments(args)
        executor.check_backend(args.backend)
    except (ValueError, FileNotFoundError, RuntimeError) as exc:
        print(f"baxter2048 evaluate: error: {exc}", file=sys.stderr)
        return 2
    if args.backend == "ray":
        _start_ray_early(args)
    try:
        return _run(args)
    except executor.GameError as exc:  # a game raised: the figures so far are written all the same
        print(f"baxter2048 evaluate: error: {exc}", file=sys.stderr)
        _write_json(args.json, getattr(exc, "summary", None))
        return 1
    except (ValueError, FileNotFoundError) as exc:  # before the games: a bad agent, a records file refused
        print(f"baxter2048 evaluate: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if args.backend == "ray":
            from baxter2048.evaluate import ray_backend

            ray_backend.settle_early(args.address)


def _start_ray_early(args) -> None:
    """Ray's runtime (or the cluster's connection) and the workers' actors start while this process
    loads the agent and reads the records; the actors import what the games will (ray_backend)."""
    from baxter2048.evaluate import ray_backend

    base, _, path = args.agent.partition(":")
    if base not in ("random", "expectimax", "dqn") or (base == "dqn" and path and not os.path.isfile(path)):
        return  # an agent that cannot load: its error comes at once, no runtime started for nothing
    modules = ["baxter2048.evaluate.engine"]
    if args.robot or base == "dqn":
        modules.insert(0, "torch")
    if args.robot:
        modules.append("baxter2048.evaluate.robot")
    ray_backend.connect_early(args.address, min(args.workers, args.games), tuple(modules))


def _write_json(path: str | None, out: dict | None) -> None:
    if path and out is not None:
        with open(path, "w") as f:
            json.dump(out, f, indent=1)


def _run(args) -> int:
    if args.robot:
        from baxter2048.evaluate import robot  # MuJoCo, the renderer and torch: only for robot games

        out = robot.evaluate(args.agent, args.games, args.seed, args.workers, args.max_moves,
                             progress=not args.quiet, records_path=args.records, reality=args.reality,
                             reality_seed=args.reality_seed, faults=args.faults, backend=args.backend,
                             address=args.address)
        text = robot.format_table(out)
    else:
        out = evaluate(args.agent, args.games, args.seed, args.workers, args.max_moves, progress=not args.quiet,
                       records_path=args.records, backend=args.backend, address=args.address)
        text = format_table(out)
    print(text)
    if not out["complete"]:
        print(f"incomplete: {len(out['missing_seeds'])} of {args.games} games missing"
              + (" (interrupted)" if out.get("interrupted") else ""), file=sys.stderr)
    _write_json(args.json, out)
    if out.get("interrupted"):
        return 130
    return 0 if out["complete"] else 1
