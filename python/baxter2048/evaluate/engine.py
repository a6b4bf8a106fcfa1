"""Many games of one agent on the game engine, with no robot: game i uses seed S + i, so any game can
be replayed alone. Random and expectimax games are played whole in C++; a Python agent (the DQN)
chooses here and the engine steps."""

from __future__ import annotations

import functools
import time

from baxter2048 import game, policy
from baxter2048._core import game as core
from baxter2048.evaluate import executor
from baxter2048.evaluate.records import GameRecord, RunKey
from baxter2048.evaluate.runner import Played, check_agent, check_run, play_recorded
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


def player(agent_name: str, max_moves: int = -1):
    """The executor's factory: a worker's `play(seed) -> record JSON` (a Python agent loaded once)."""
    _init_worker(agent_name)
    return functools.partial(_play_json, agent_name, max_moves)


def _play_json(agent_name: str, max_moves: int, seed: int) -> dict:
    return play_one(agent_name, seed, max_moves).to_json()


# --- the runner ---------------------------------------------------------------------------------
def play_games(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1, progress: bool = True,
               records_path: str | None = None, backend: str = "local", address: str | None = None) -> Played:
    """The records of games seed .. seed + games - 1 (sorted by seed) and what did not come back; each
    appended to records_path (JSONL) as it ends, and those of this run already there not played again."""
    check_run(games, max_moves, seed)
    workers = executor.check_workers(workers, backend)
    check_agent(agent)  # fail early, in this process, on a bad name or bad weights
    key = RunKey.of(agent, max_moves)
    seeds = list(range(seed, seed + games))
    # Random games take microseconds: batch them. Searching agents take minutes a game: one at a time.
    chunk = max(1, min(64, games // (8 * workers))) if agent == "random" else 1
    return play_recorded(functools.partial(player, agent, max_moves), seeds, key, workers=workers,
                         records_path=records_path, backend=backend, address=address, chunk=chunk,
                         desc=f"evaluate {agent}", progress=progress, start_method="fork", inline=True)


def evaluate(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1,
             progress: bool = True, records_path: str | None = None, backend: str = "local",
             address: str | None = None) -> dict:
    """The reach summary (stats.summarize) of games seed .. seed + games - 1 on the engine, and whether
    every game came back ("complete", "missing_seeds", "lost_workers")."""
    played = play_games(agent, games, seed, workers, max_moves, progress, records_path, backend, address)
    out = {**summarize(agent, seed, [r.to_json() for r in played.records]), **played.status()}
    played.raise_error(out)
    return out
