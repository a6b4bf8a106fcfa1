"""`baxter2048 train-dqn`: every DQNConfig field as a flag, then train, then a greedy evaluation of the
best weights on unseen seeds 0, 1, ... (train.py says which seeds training and validation use).
With --sweep SPEC: a grid of such runs on Ray (policy/sweep.py)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import torch

from baxter2048.policy.agent import DQNAgent
from baxter2048.policy.greedy import play_greedy_games, summarize_games
from baxter2048.policy.train import DQNConfig, train


def add_arguments(parser: argparse.ArgumentParser) -> None:
    for f in dataclasses.fields(DQNConfig):
        flag = "--" + f.name.replace("_", "-")
        helptext = f"{f.metadata.get('help', '')} (default {f.default})"
        if f.type in ("bool", bool):
            parser.add_argument(flag, type=_parse_bool, default=f.default, metavar="{true,false}", help=helptext)
        else:
            kind = {"int": int, "float": float, "str": str}[f.type if isinstance(f.type, str) else f.type.__name__]
            parser.add_argument(flag, type=kind, default=f.default, choices=f.metadata.get("choices"), help=helptext)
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
    parser.add_argument(
        "--sweep",
        default=None,
        metavar="SPEC",
        help="a grid of train-dqn runs as Ray Tune trials (one CPU each), every other flag as given: SPEC is "
        "'key=v1,v2;key2=w1,w2' (keys: the options above, e.g. seed=0,1;learning-rate=1e-4,3e-4) or a JSON "
        "object {\"seed\": [0, 1], \"learning_rate\": [1e-4, 3e-4]}; each run in its own folder under "
        "the folder of --out, sweep/NNN_key=value,...; a table at the end, and the best run's weights "
        "(final evaluation's reach at --target, then mean score) copied to --out",
    )
    parser.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="--sweep: the Ray cluster to run on (auto, or HOST:PORT; default: a Ray runtime on this machine)",
    )


def _parse_bool(text: str) -> bool:
    if text.lower() in ("1", "true", "yes", "on"):
        return True
    if text.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {text!r}")


def run(args: argparse.Namespace) -> int:
    if args.sweep is not None:
        return _run_sweep(args)
    if args.address is not None:
        print("baxter2048 train-dqn: --address is the sweep's Ray cluster: add --sweep SPEC", file=sys.stderr)
        return 2
    try:
        result = train_and_evaluate(args)
    except (ValueError, FileNotFoundError) as exc:
        print(f"baxter2048 train-dqn: {exc}", file=sys.stderr)
        return 2
    return 0 if result is not None else 2


def _run_sweep(args: argparse.Namespace) -> int:
    from baxter2048.policy import sweep

    if args.resume is not None:
        print("baxter2048 train-dqn: --resume continues one run, not a sweep", file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    try:
        return sweep.run_sweep(args, train_and_evaluate, parser)
    except (ValueError, RuntimeError, ConnectionError) as exc:
        print(f"baxter2048 train-dqn: {exc}", file=sys.stderr)
        return 2


def train_and_evaluate(args: argparse.Namespace) -> dict:
    """One train-dqn run: train, print, the final evaluation, --json; returns the figures."""
    torch.set_num_threads(args.threads)
    cfg = DQNConfig(**{f.name: getattr(args, f.name) for f in dataclasses.fields(DQNConfig)})
    result = train(cfg, args.out, args.resume, progress=not args.no_progress)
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
    return result
