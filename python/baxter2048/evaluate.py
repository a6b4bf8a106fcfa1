"""`baxter2048 evaluate`: play many games with one agent and report how often each tile is reached
(the paper's Table I) and how many moves it took (Table II). Game i uses seed S + i, so any game can
be replayed alone."""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import os
import sys
import time

from tqdm import tqdm

REPORT_TILES = (128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768)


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


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k/n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return (lo, hi)


# --- workers ------------------------------------------------------------------------------------
_AGENT = None


def _init_worker(agent_name: str) -> None:
    global _AGENT
    if agent_name.partition(":")[0] == "dqn":
        import torch

        torch.set_num_threads(1)
        from baxter2048.agents import make_agent

        _AGENT = make_agent(agent_name)


def _play_one(job: tuple[str, int, int]) -> dict:
    agent_name, seed, max_moves = job
    from baxter2048 import agents, game

    if agent_name == "random":
        return game.play_random_game(seed, max_moves)
    base, _, preset = agent_name.partition(":")
    if base == "expectimax":
        from baxter2048._core import game as core

        return core.play_expectimax_game(seed, agents.expectimax_settings(preset or "fast"), max_moves)
    # A Python agent: the loop is here, the engine in C++.
    agent = _AGENT if _AGENT is not None else agents.make_agent(agent_name, seed=seed)
    agent.reset()
    g = game.Game(seed)
    first_reach = {t: 0 for t in (2, 4) if g.max_tile >= t}
    decision_s = 0.0
    while not g.over and (max_moves < 0 or g.moves < max_moves):
        t0 = time.perf_counter()
        a = agent.act(g.board)
        decision_s += time.perf_counter() - t0
        moved, _ = g.step(a)
        if not moved:
            raise RuntimeError(f"agent {agent_name} chose illegal action {a} in game seed {seed}")
        t = g.max_tile
        while t >= 2 and t not in first_reach:
            first_reach[t] = g.moves
            t //= 2
    return {"seed": seed, "score": g.score, "moves": g.moves, "max_tile": g.max_tile,
            "first_reach": first_reach, "decision_s": decision_s}


# --- aggregation --------------------------------------------------------------------------------
def summarize(agent: str, seed: int, records: list[dict]) -> dict:
    n = len(records)
    reach, ci, moves_to = {}, {}, {}
    for t in REPORT_TILES:
        hit = [r for r in records if r["max_tile"] >= t]
        reach[str(t)] = len(hit) / n if n else 0.0
        ci[str(t)] = list(wilson(len(hit), n))
        moves_to[str(t)] = (sum(r["first_reach"][t] for r in hit) / len(hit)) if hit else None
    hist: dict[str, int] = {}
    for r in sorted(records, key=lambda r: r["max_tile"]):
        hist[str(r["max_tile"])] = hist.get(str(r["max_tile"]), 0) + 1
    total_moves = sum(r["moves"] for r in records)
    return {
        "agent": agent,
        "games": n,
        "seed": seed,
        "reach": reach,
        "reach_ci95": ci,
        "moves_to_reach": moves_to,
        "moves_per_game": total_moves / n if n else 0.0,
        "mean_score": sum(r["score"] for r in records) / n if n else 0.0,
        "max_tile_hist": hist,
        "seconds_per_move": sum(r["decision_s"] for r in records) / total_moves if total_moves else 0.0,
    }


def format_table(s: dict) -> str:
    lines = [f"{s['agent']}: {s['games']} games, seeds {s['seed']}..{s['seed'] + s['games'] - 1}",
             f"{'tile':>6} {'reach %':>8} {'95% CI':>15} {'moves to reach':>15}"]
    for t in REPORT_TILES:
        k = str(t)
        lo, hi = s["reach_ci95"][k]
        m = s["moves_to_reach"][k]
        lines.append(f"{t:>6} {100 * s['reach'][k]:>8.2f} {f'{100 * lo:.1f}-{100 * hi:.1f}':>15} "
                     f"{'-' if m is None else f'{m:.1f}':>15}")
    lines.append(f"moves/game {s['moves_per_game']:.1f}   mean score {s['mean_score']:.0f}   "
                 f"decision {1000 * s['seconds_per_move']:.3f} ms/move")
    return "\n".join(lines)


def evaluate(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1,
             progress: bool = True, records_path: str | None = None) -> dict:
    if games < 1:
        raise ValueError("--games must be at least 1")
    from baxter2048.agents import make_agent

    make_agent(agent)  # fail early, in this process, on a bad name or missing weights
    jobs = [(agent, seed + i, max_moves) for i in range(games)]
    bar = tqdm(total=games, desc=f"evaluate {agent}", unit="game", disable=not progress, file=sys.stderr)
    records = []
    sink = open(records_path, "a") if records_path else None

    def done(r: dict) -> None:
        records.append(r)
        if sink:
            sink.write(json.dumps(r) + "\n")
            sink.flush()
        bar.update()
        bar.set_postfix(best=max(x["max_tile"] for x in records))

    if workers <= 1:
        _init_worker(agent)
        for j in jobs:
            done(_play_one(j))
    else:
        # Random games take microseconds: batch them. Searching agents take minutes a game: one at a time.
        chunk = max(1, min(64, games // (8 * workers))) if agent == "random" else 1
        with mp.get_context("fork").Pool(workers, initializer=_init_worker, initargs=(agent,)) as pool:
            for r in pool.imap_unordered(_play_one, jobs, chunksize=chunk):
                done(r)
    bar.close()
    if sink:
        sink.close()
    records.sort(key=lambda r: r["seed"])
    return summarize(agent, seed, records)


def run(args) -> int:
    if args.robot:
        try:
            from baxter2048 import robot
        except ModuleNotFoundError:
            print("evaluate --robot: the end-to-end robot loop (baxter2048.robot) is not part of this build yet",
                  file=sys.stderr)
            return 2
        return robot.evaluate_command(args)
    s = evaluate(args.agent, args.games, args.seed, args.workers, args.max_moves, progress=not args.quiet,
                 records_path=args.records)
    print(format_table(s))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(s, f, indent=1)
    return 0
