"""Figures over many games, in one place: the Wilson interval, the first-reach bookkeeping and the
reach summary (the paper's Tables I and II) that the engine, the robot and the DQN's validation share.

    reach = FirstReach()                       # per game
    reach.update(max_tile, moves)              # after every move
    record = {"seed": s, "score": ..., "moves": ..., "max_tile": ..., "first_reach": reach.moves,
              "decision_s": ...}
    summary = summarize("dqn", seed, records)  # reach rates, 95 % intervals, moves to reach
"""

from __future__ import annotations

import math

REPORT_TILES = (128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768)
Z95 = 1.959964  # the normal quantile of a two-sided 95 % interval


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion k/n (95 % by default). n = 0 gives (0, 1); k = 0 and
    k = n give exact 0 and 1 ends (the formula's rounding would leave them a hair inside)."""
    if n < 0 or not 0 <= k <= max(n, 0):
        raise ValueError(f"wilson: need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return (lo, hi)


class FirstReach:
    """The move count at which each tile value first appeared in a game. Tiles below the first one
    seen count as reached at the same move (a board that starts with a 4 has reached 2 at move 0)."""

    def __init__(self) -> None:
        self.moves: dict[int, int] = {}

    def update(self, max_tile: int, moves: int) -> None:
        t = int(max_tile)
        while t >= 2 and t not in self.moves:
            self.moves[t] = int(moves)
            t //= 2

    def as_json(self) -> dict[str, int]:
        return {str(t): m for t, m in sorted(self.moves.items())}


def summarize(agent: str, seed: int, records: list[dict], tiles=REPORT_TILES) -> dict:
    """Reach rate, its 95 % interval and the mean moves to first reach of each tile; moves per game,
    mean score, the max-tile histogram and the decision time per move. A record has seed, score,
    moves, max_tile, first_reach ({tile: move}, int or str keys) and decision_s."""
    n = len(records)
    reach, ci, moves_to = {}, {}, {}
    for t in tiles:
        hit = [r for r in records if r["max_tile"] >= t]
        reach[str(t)] = len(hit) / n if n else 0.0
        ci[str(t)] = list(wilson(len(hit), n))
        moves_to[str(t)] = (sum(_first(r, t) for r in hit) / len(hit)) if hit else None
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
        "seconds_per_move": sum(r.get("decision_s", 0.0) for r in records) / total_moves if total_moves else 0.0,
    }


def _first(record: dict, tile: int) -> int:
    fr = record["first_reach"]
    return fr[tile] if tile in fr else fr[str(tile)]


def format_table(s: dict, tiles=REPORT_TILES) -> str:
    lines = [f"{s['agent']}: {s['games']} games, seeds {s['seed']}..{s['seed'] + s['games'] - 1}",
             f"{'tile':>6} {'reach %':>8} {'95% CI':>15} {'moves to reach':>15}"]
    for t in tiles:
        k = str(t)
        lo, hi = s["reach_ci95"][k]
        m = s["moves_to_reach"][k]
        lines.append(f"{t:>6} {100 * s['reach'][k]:>8.2f} {f'{100 * lo:.1f}-{100 * hi:.1f}':>15} "
                     f"{'-' if m is None else f'{m:.1f}':>15}")
    lines.append(f"moves/game {s['moves_per_game']:.1f}   mean score {s['mean_score']:.0f}   "
                 f"decision {1000 * s['seconds_per_move']:.3f} ms/move")
    return "\n".join(lines)
