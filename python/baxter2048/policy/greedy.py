"""Greedy play of many games at once with a Q-network (one batched forward pass a move for all live
games), and its reach figures: the trainer's validation and train-dqn's final evaluation. The figures
come from `baxter2048.stats` (first reach, Wilson interval, summary), as every other evaluation's do."""

from __future__ import annotations

import numpy as np
import torch

from baxter2048 import game, stats
from baxter2048.policy.encoding import History, encode_boards
from baxter2048.policy.network import QNetwork, masked_argmax

REACH_TILES = (64, 128, 256, 512, 1024, 2048)


@torch.no_grad()
def play_greedy_games(network: QNetwork, seeds, max_moves: int = 1_000_000) -> list[dict]:
    """Plays one game a seed to its end with the greedy masked policy. Returns a record a game, as
    `stats.summarize` reads them: seed, score, moves, max_tile, first_reach ({tile: moves made when it
    first appeared})."""
    games = [game.Game(int(s)) for s in seeds]
    reach = [stats.FirstReach() for _ in games]
    for g, r in zip(games, reach, strict=True):
        r.update(g.max_tile, g.moves)
    history = History(len(games), network.history)
    history.start([g.bits for g in games])
    live = np.arange(len(games))
    while len(live):
        legal = game.legal_mask_bits(history.states[live, 0])
        still = legal.any(axis=1) & (np.array([games[i].moves for i in live]) < max_moves)
        live, legal = live[still], legal[still]
        if not len(live):
            break
        q = network(encode_boards(history.states[live], history.actions[live], network.num_values))
        chosen = masked_argmax(q, torch.from_numpy(legal)).numpy()
        for i, a in zip(live, chosen, strict=True):
            games[i].step(int(a))
            reach[i].update(games[i].max_tile, games[i].moves)
        history.push(chosen, [games[i].bits for i in live], rows=live)
    return [
        {"seed": g.seed, "score": g.score, "moves": g.moves, "max_tile": g.max_tile, "first_reach": r.moves}
        for g, r in zip(games, reach, strict=True)
    ]


def summarize_games(records: list[dict]) -> dict:
    """Reach rates with 95 % CIs, and mean moves to each reached tile, as train-dqn reports them."""
    s = stats.summarize("dqn", records[0]["seed"] if records else 0, records, tiles=REACH_TILES)
    return {
        "games": s["games"],
        "mean_score": s["mean_score"],
        "mean_moves": s["moves_per_game"],
        "reach": {
            str(t): {
                "rate": s["reach"][str(t)],
                "ci95": s["reach_ci95"][str(t)],
                "mean_moves_to": s["moves_to_reach"][str(t)],
            }
            for t in REACH_TILES
        },
    }
