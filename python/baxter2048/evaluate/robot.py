"""Many games of one agent on the simulated robot, beside the same games on the engine (the
simulator column of the paper's Tables I and II), with each worker's memory after every game.

With --records PATH each finished robot game is appended to PATH as it ends, and a rerun with the
same PATH and options plays only the seeds not yet in it (a long evaluation survives an interruption
and its workers' deaths: evaluate.executor)."""

from __future__ import annotations

import ctypes
import functools
import gc
import os
import time

import numpy as np

from baxter2048 import robot
from baxter2048.evaluate import engine, executor
from baxter2048.evaluate.records import GameRecord, RunKey, resume
from baxter2048.evaluate.runner import Played, check_run, play_recorded
from baxter2048.stats import REPORT_TILES, summarize

COMPARED_TILES = tuple(str(t) for t in REPORT_TILES if t <= 2048)  # the robot/simulator difference

_GAMES_IN_PROCESS = 0


def rss_mb() -> float:
    """Resident set size of this process now (Linux /proc), in MB."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def record_of(rep: robot.GameReport) -> GameRecord:
    """A robot game's GameRecord: its score and max tile as the referee saw them, its moves and first
    reaches as the robot counted them, and the robot's own figures (without the per-move records)."""
    figures = rep.to_json()
    figures["captures"] = sum(m["captures"] for m in figures["moves"])
    for k in ("seed", "agent", "score", "max_tile", "moves_applied", "first_reach", "moves"):
        figures.pop(k)
    return GameRecord(seed=rep.seed, agent=rep.agent, score=rep.score, moves=rep.moves_applied,
                      max_tile=rep.max_tile, first_reach={int(t): m for t, m in rep.first_reach.items()},
                      decision_s=rep.time_split_s["policy"], robot=figures)


def _release_freed_memory() -> None:
    """Hands the C heap's freed pages back to the system (glibc's malloc_trim): a game's worlds,
    renderers and plans, freed, stay in malloc's arenas otherwise. Without it the workers of a
    100-game `nominal` run grew 25-27 % from their first game to their last (about 530 -> 670 MB);
    with it, 1.1-1.5 % over 100 `nominal` games with faults and 6.5 % over 50 `hard` ones (433 -> 461
    MB, +0.6-1.1 % after the third game). Elsewhere than glibc: nothing to do."""
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def play_one(agent_name: str, seed: int, max_moves: int = -1, reality: str = "ideal",
             reality_seed: int | None = None, faults: float = 0.0) -> GameRecord:
    """One robot game in a worker process: one planner thread, one torch thread (the workers share
    the cores), and the worker's RSS after it (a leak in the C++ core or the loop shows as growth)."""
    global _GAMES_IN_PROCESS
    import torch

    torch.set_num_threads(1)
    rep = robot.play_game(agent_name, seed, max_moves, progress=False,
                          settings=robot.RobotSettings(planner_threads=1), reality=reality,
                          reality_seed=reality_seed, faults=faults)
    record = record_of(rep)
    del rep
    gc.collect()
    _release_freed_memory()
    _GAMES_IN_PROCESS += 1
    record.robot["worker"] = {"pid": os.getpid(), "game_index": _GAMES_IN_PROCESS, "rss_mb": rss_mb()}
    return record


def player(agent_name: str, max_moves: int, reality: str, first_seed: int, reality_seed: int | None,
           faults: float = 0.0):
    """The executor's factory: a worker's `play(seed) -> record JSON`."""
    return functools.partial(_play_json, agent_name, max_moves, reality, first_seed, reality_seed, faults)


def _play_json(agent_name, max_moves, reality, first_seed, reality_seed, faults, seed: int) -> dict:
    world = _world_seed(seed, first_seed, reality_seed)
    return play_one(agent_name, seed, max_moves, reality, world, faults).to_json()


def _world_seed(seed: int, first_seed: int, reality_seed: int | None) -> int:
    """Game `seed`'s world is drawn from reality_seed + (seed - first_seed) (default: its own seed)."""
    return seed if reality_seed is None else reality_seed + (seed - first_seed)


def rss_growth(workers: list[dict]) -> dict:
    """Per worker (pid, game_index, rss_mb after each of its games): RSS after its first game and its
    last, the most, and the growth between first and last (fraction)."""
    by_pid: dict[int, list[tuple[int, float]]] = {}
    for w in workers:
        by_pid.setdefault(w["pid"], []).append((w["game_index"], w["rss_mb"]))
    out = {}
    for pid, xs in sorted(by_pid.items()):
        xs.sort()
        first, last = xs[0][1], xs[-1][1]
        out[str(pid)] = {"games": len(xs), "rss_first_mb": first, "rss_last_mb": last,
                         "rss_max_mb": max(x[1] for x in xs), "growth": (last - first) / first}
    return out


def _run_key(agent: str, max_moves: int, reality: str, faults: float) -> RunKey:
    return RunKey.of(agent, max_moves, robot=True, reality=reality, faults=faults)


def _record_world(reality: str, seed: int, reality_seed: int | None):
    """The world seed a record keeps for game `first seed`..: none in the ideal world (no draw)."""
    return lambda s: None if reality == "ideal" else _world_seed(s, seed, reality_seed)


def play_games(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1, progress: bool = True,
               records_path: str | None = None, reality: str = "ideal", reality_seed: int | None = None,
               faults: float = 0.0, backend: str = "local", address: str | None = None,
               resumed: dict[int, GameRecord] | None = None) -> Played:
    """Robot games seed .. seed + games - 1 (those of this run already in records_path not replayed),
    sorted by seed, and what did not come back. Game seed + i's world is drawn from reality_seed + i
    (default: seed + i)."""
    check_run(games, max_moves, seed)
    check_faults(faults)
    workers = executor.check_workers(workers, backend)
    seeds = list(range(seed, seed + games))
    # spawn: the parent holds torch's threads and, after the engine's games, maybe a renderer
    return play_recorded(functools.partial(player, agent, max_moves, reality, seed, reality_seed, faults), seeds,
                         _run_key(agent, max_moves, reality, faults), workers=workers, records_path=records_path,
                         world_seed=_record_world(reality, seed, reality_seed), backend=backend, address=address,
                         desc=f"robot {agent}", progress=progress, start_method="spawn", resumed=resumed)


def check_faults(rate: float) -> None:
    """--faults: the rate of drawn faults a move, in [0, 1] (ValueError naming the value)."""
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0.0 <= rate <= 1.0:
        raise ValueError(f"--faults must be a rate between 0 and 1, got {rate!r}")


def localization_figures(figures: list[dict]) -> dict:
    """Per game, the phone's true offset and the errors of its localization (the referee's), and
    their medians and maxima."""
    keys = ("true_offset_mm", "position_error_mm", "yaw_error_deg", "height_error_mm")
    per_game = []
    for f in figures:
        phone = (f.get("reality") or {}).get("phone") or {}
        if "position_error_mm" in phone:
            per_game.append({"seed": f["reality"]["seed"], **{k: phone[k] for k in keys}})
    out: dict = {"games": per_game}
    for k in keys:
        values = [g[k] for g in per_game]
        out[k] = {"median": float(np.median(values)), "max": float(np.max(values))} if values else None
    return out


def evaluate(agent: str, games: int, seed: int, workers: int = 1, max_moves: int = -1, progress: bool = True,
             records_path: str | None = None, reality: str = "ideal", reality_seed: int | None = None,
             faults: float = 0.0, backend: str = "local", address: str | None = None) -> dict:
    """The robot's summary beside the engine's on the same seeds, their difference in percentage
    points, and the robot's totals (misreads, unsafe touches, failures, retries, captures per move,
    worker memory), the reality level and each game's localization errors, and whether every robot
    game came back ("complete", "missing_seeds")."""
    check_run(games, max_moves, seed)
    check_faults(faults)
    # the records first: a file of another run is refused before any game is played
    resumed = resume(records_path, _run_key(agent, max_moves, reality, faults), range(seed, seed + games),
                     _record_world(reality, seed, reality_seed))
    t0 = time.perf_counter()
    sim_summary = engine.evaluate(agent, games, seed, workers, max_moves, progress=progress, backend=backend,
                                  address=address)
    t1 = time.perf_counter()
    if sim_summary.get("interrupted"):
        played = Played(sorted(resumed.values(), key=lambda r: r.seed),
                        sorted(set(range(seed, seed + games)) - resumed.keys()), interrupted=True)
    else:
        played = play_games(agent, games, seed, workers, max_moves, progress, records_path, reality, reality_seed,
                            faults, backend, address, resumed)
    wall = {"simulator": t1 - t0, "robot": time.perf_counter() - t1}  # each column's games, workers' start included
    records = played.records
    robot_summary = summarize(agent + "@robot", seed, [r.to_json() for r in records])
    figures = [r.robot for r in records]
    out = {"simulator": sim_summary, "robot": robot_summary,
           "difference_pp": {k: 100 * (robot_summary["reach"][k] - sim_summary["reach"][k])
                             for k in COMPARED_TILES},
           "misreads_applied": sum(f["misreads_applied"] for f in figures),
           "unsafe_touches": sum(f["unsafe_touches"] for f in figures),
           "failures": [f["failure"] for f in figures if f["failure"]],
           "retries": {k: sum(f["retries"][k] for f in figures) for k in ("capture", "swipe")},
           "captures_per_move": captures_per_move(records),
           "reality": reality,
           "faults_rate": faults,
           "faults": fault_totals(figures),
           "localization": localization_figures(figures),
           "worker_rss": rss_growth([f["worker"] for f in figures if "worker" in f]),
           "wall_s": wall,
           **played.status()}
    played.raise_error(out)
    return out


def fault_totals(figures: list[dict]) -> dict:
    """The games' fault accounts summed: per class {injected, detected, recovered, unobservable} and
    "unmatched" per symptom (robot.referee.fault_accounts); empty when no game had faults drawn."""
    out: dict = {}
    for f in figures:
        for name, counts in (f.get("faults") or {}).items():
            acc = out.setdefault(name, {})
            for k, n in counts.items():
                acc[k] = acc.get(k, 0) + n
    return out


def captures_per_move(records: list[GameRecord]) -> float | None:
    """Hand-camera captures per applied move, over every game (the per-move records' captures)."""
    moves = sum(r.moves for r in records)
    captures = sum(r.robot.get("captures", 0) for r in records)
    return captures / moves if moves else None


def format_table(out: dict) -> str:
    sim_summary, robot_summary = out["simulator"], out["robot"]
    lines = [f"{'tile':>6} {'simulator %':>12} {'robot %':>9} {'diff pp':>8} {'sim moves':>10} {'robot moves':>12}"]
    for k in COMPARED_TILES:
        sm, rm = sim_summary["moves_to_reach"][k], robot_summary["moves_to_reach"][k]
        lines.append(f"{k:>6} {100 * sim_summary['reach'][k]:>12.2f} {100 * robot_summary['reach'][k]:>9.2f} "
                     f"{out['difference_pp'][k]:>8.2f} {'-' if sm is None else f'{sm:.1f}':>10} "
                     f"{'-' if rm is None else f'{rm:.1f}':>12}")
    lines.append(f"misreads applied {out['misreads_applied']}, unsafe touches {out['unsafe_touches']}, "
                 f"failures {len(out['failures'])}, retries {out['retries']}, captures per move "
                 f"{out['captures_per_move'] or 0:.2f}")
    loc = out.get("localization") or {}
    if loc.get("position_error_mm"):
        lines.append(f"reality {out['reality']}: phone found to {loc['position_error_mm']['median']:.3f} mm "
                     f"(max {loc['position_error_mm']['max']:.3f}), yaw {loc['yaw_error_deg']['median']:.3f} deg "
                     f"(max {loc['yaw_error_deg']['max']:.3f}), height {loc['height_error_mm']['median']:.3f} mm "
                     f"(max {loc['height_error_mm']['max']:.3f}) over {len(loc['games'])} games")
    for pid, w in out["worker_rss"].items():
        lines.append(f"worker {pid}: {w['games']} games, RSS {w['rss_first_mb']:.0f} MB after its first, "
                     f"{w['rss_last_mb']:.0f} MB after its last ({100 * w['growth']:+.1f} %)")
    return "\n".join(lines)
