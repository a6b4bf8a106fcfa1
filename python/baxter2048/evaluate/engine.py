"""Many games of one agent on the game engine, with no robot: game i uses seed S + i, so any game can
be replayed alone. Random and expectimax games are played whole in C++; a Python agent (the DQN)
chooses here and the engine steps."""

from __future__ import annotations

import multiprocessing as mp
import sys
import time

from tqdm import tqdm

from baxter2048 import game, policy
from baxter2048._core import game as core
from baxter2048.evaluate.records import GameRecord, RecordSink
from baxter2048.stats import FirstReach, summarize

# --- workers ------------------------------------------------------------------------------------
_AGENT = None  # per worker process: a Python agent is loaded once, not once a game


def _init_worker(agent_name: str) -> None:
    global _AGENT
    if agent_name.partition(":")[0] == "dqn":
        import torch

        torch.set_num_threads(1)
        _AGENT = policy.make_agent(agent_name)


def play_one(agent_name: str, seed: int, max_moves: int = -1) -> GameRecord:
    """One engine game of `agent_name` on `seed`, at most max_moves moves (-1: to the end)."""
    if agent_name == "random":
        return GameRecord(agent=agent_name, **game.play_random_game(seed, max_moves))
    base, _, preset = agent_name.partition(":")
    if base == "expectimax":
        settings = policy.expectimax_settings(preset or "fast")
        return GameRecord(agent=agent_name, **core.play_expectimax_game(seed, settings, max_moves))
    agent = _AGENT if _AGENT is not None else policy.make_agent(agent_name, seed=seed)
    agent.reset()
    g = game.Game(seed)
    reach = FirstReach()
    reach.update(g.max_tile, 0)
    decision_s = 0.0
    while not g.over and (max_moves < 0 or g.moves < max_moves):
        t0 = time.perf_counter()
        a = agent.act(g.board)
        decision_s += time.perf_counter() - t0
        moved, _ = g.step(a)
        if not moved:
            raise RuntimeError(f"agent {agent_name} chose illegal action {a} in game seed {seed}")
        reach.update(g.max_tile, g.moves)
    return GameRecord(seed=seed, agent=agent_name, score=g.score, moves=g.moves, max_tile=g.max_tile,
                      first_reach=reach.moves, decision_s=decision_s)


def _play_job(job: tuple[str, int, int]) -> GameRecord:
    return play_one(*job)


# --- the runner ---------------------------------------------------------------------------------
def play_games(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1, progress: bool = True,
               records_path: str | None = None) -> list[GameRecord]:
    """The records of games seed .. seed + games - 1, sorted by seed; each appended to records_path
    (JSONL) as it ends."""
    if games < 1:
        raise ValueError("--games must be at least 1")
    policy.make_agent(agent)  # fail early, in this process, on a bad name or missing weights
    jobs = [(agent, seed + i, max_moves) for i in range(games)]
    bar = tqdm(total=games, desc=f"evaluate {agent}", unit="game", disable=not progress, file=sys.stderr)
    records: list[GameRecord] = []
    with RecordSink(records_path) as sink:
        def done(r: GameRecord) -> None:
            records.append(r)
            sink.write(r)
            bar.update()
            bar.set_postfix(best=max(x.max_tile for x in records), refresh=False)

        if workers <= 1:
            _init_worker(agent)
            for j in jobs:
                done(_play_job(j))
        else:
            # Random games take microseconds: batch them. Searching agents take minutes a game: one at a time.
            chunk = max(1, min(64, games // (8 * workers))) if agent == "random" else 1
            with mp.get_context("fork").Pool(workers, initializer=_init_worker, initargs=(agent,)) as pool:
                for r in pool.imap_unordered(_play_job, jobs, chunksize=chunk):
                    done(r)
    bar.close()
    records.sort(key=lambda r: r.seed)
    return records


def evaluate(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1,
             progress: bool = True, records_path: str | None = None) -> dict:
    """The reach summary (stats.summarize) of games seed .. seed + games - 1 on the engine."""
    records = play_games(agent, games, seed, workers, max_moves, progress, records_path)
    return summarize(agent, seed, [r.to_json() for r in records])
