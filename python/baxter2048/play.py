"""`baxter2048 play`: one game. By default the end-to-end robot game (camera, recognition, policy,
iLQR swipes on the simulated phone); `--terminal` plays the game engine directly in the terminal,
drawing the board after every move."""

from __future__ import annotations

import json
import os
import sys
import time


def reality_level(text: str) -> str:
    """argparse type of --reality: a level of baxter2048.reality, or an error listing the levels."""
    import argparse

    from baxter2048.reality import LEVELS

    if text not in LEVELS:
        raise argparse.ArgumentTypeError(f"unknown reality level {text!r}: the levels are {', '.join(LEVELS)}")
    return text


def whole_number(least: int, meaning: str = ""):
    """argparse type: an integer >= least, or an error saying the range (`meaning`: what `least` means)."""
    import argparse

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be at least {least}{meaning}, got {value}")
        return value

    parse.__name__ = "whole number"
    return parse


SEED_MAX = 2**64 - 1  # the engine's seeds are unsigned 64-bit


def seed_number(text: str) -> int:
    """argparse type of a seed: a whole number from 0 to 2**64 - 1."""
    import argparse

    value = whole_number(0)(text)
    if value > SEED_MAX:
        raise argparse.ArgumentTypeError(f"must be at most 2**64 - 1, got {value}")
    return value


def max_moves_limit(text: str) -> int:
    """argparse type of --max-moves: -1 (no limit) or a number of moves, 0 or more."""
    return whole_number(-1, " (-1: no limit; otherwise a number of moves)")(text)


def fault_rate(text: str) -> float:
    """argparse type of --faults: the rate of drawn faults a move, in [0, 1]."""
    import argparse
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a rate between 0 and 1, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise argparse.ArgumentTypeError(f"must be a rate between 0 and 1, got {text}")
    return value


def seconds(text: str) -> float:
    """argparse type of a pause: seconds, 0 or more."""
    import argparse
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be 0 seconds or more, got {text}")
    return value


def add_faults_argument(p) -> None:
    p.add_argument("--faults", type=fault_rate, default=0.0, metavar="RATE",
                   help="robot games: the rate of drawn faults a move (0 to 1; baxter2048.faults)")


def add_reality_arguments(p) -> None:
    """--reality and --reality-seed, as play, evaluate --robot and swipes take them."""
    p.add_argument("--reality", type=reality_level, default="ideal", metavar="LEVEL",
                   help="how the world differs from what the robot believes: ideal (none), nominal or hard "
                        "(baxter2048.reality)")
    p.add_argument("--reality-seed", type=seed_number, default=None, metavar="SEED",
                   help="seed of the world's draw (default: the game's seed)")


def add_arguments(p) -> None:
    p.add_argument("--agent", default=None, help="dqn | expectimax | expectimax:deep | random "
                   "(default: dqn on the robot, expectimax in the terminal)")
    p.add_argument("--seed", type=seed_number, default=0)
    p.add_argument("--max-moves", type=max_moves_limit, default=-1, help="stop after this many moves (-1: never)")
    p.add_argument("--video", metavar="PATH", help="robot only: write an .mp4 or .gif")
    p.add_argument("--json", metavar="PATH", help="write the game's record as JSON")
    p.add_argument("--terminal", action="store_true", help="play the engine in the terminal, no robot")
    p.add_argument("--delay", type=seconds, default=0.0, help="terminal: seconds to pause after each move")
    add_reality_arguments(p)
    add_faults_argument(p)


def play_terminal(agent_name: str, seed: int, max_moves: int = -1, delay: float = 0.0, out=None) -> dict:
    from baxter2048 import game
    from baxter2048.policy import make_agent

    out = out or sys.stdout
    agent = make_agent(agent_name, seed=seed)
    agent.reset()
    g = game.Game(seed)
    t0 = time.perf_counter()
    print(game.render_text(g.board, g.score), file=out)
    interrupted = False
    try:
        while not g.over and (max_moves < 0 or g.moves < max_moves):
            a = agent.act(g.board)
            g.step(a)
            print(f"\nmove {g.moves}: {game.ACTIONS[a]}", file=out)
            print(game.render_text(g.board, g.score), file=out)
            if delay:
                time.sleep(delay)
    except KeyboardInterrupt:  # the game so far is the record, marked
        interrupted = True
    record = {"seed": seed, "agent": agent_name, "max_tile": g.max_tile, "score": g.score,
              "moves_applied": g.moves, "reached_2048_at": g.reached_2048_at,
              "wall_s": time.perf_counter() - t0}
    if interrupted:
        record["interrupted"] = True
    status = "interrupted" if interrupted else ("game over" if g.over else "stopped")
    print(f"\n{status}: max tile {g.max_tile}, score {g.score}, {g.moves} moves", file=out)
    return record


def play_robot(agent_name: str, seed: int, max_moves: int = -1, video: str | None = None, reality: str = "ideal",
               reality_seed: int | None = None, faults: float = 0.0) -> tuple[dict, bool]:
    """(the game's report as JSON, failed): one robot game, its outcome printed. Ctrl-C ends it with
    the game's report so far where the KeyboardInterrupt carries it (`.report`), else what is known
    here (seed, agent, options, wall time), marked "interrupted"."""
    from baxter2048 import robot  # MuJoCo, the renderer and torch: only for the robot game

    t0 = time.perf_counter()
    try:
        rep = robot.play_game(agent_name, seed, max_moves, video, reality=reality, reality_seed=reality_seed,
                              faults=faults)
    except KeyboardInterrupt as exc:
        print("\ninterrupted", file=sys.stderr)
        partial = getattr(exc, "report", None)  # the game's report so far, where the robot attached it
        if partial is not None:
            return {**partial.to_json(), "interrupted": True}, True
        return {"seed": seed, "agent": agent_name, "max_moves": max_moves,
                "reality": {"level": reality, "seed": seed if reality_seed is None else reality_seed},
                "faults": faults, "wall_s": time.perf_counter() - t0, "interrupted": True}, True
    over = rep.failure is None and rep.moves_applied != max_moves
    status = f"failed: {rep.failure}" if rep.failure else ("game over" if over else "stopped at --max-moves")
    print(f"{status}: max tile {rep.max_tile}, "
          f"score {rep.score}, {rep.moves_applied} moves, misreads applied {rep.misreads_applied}, "
          f"retries {rep.retries}, unsafe touches {rep.unsafe_touches}, {rep.wall_s:.1f} s wall, "
          f"{rep.sim_s:.1f} s simulated")
    phone = rep.reality.get("phone", {})
    if "position_error_mm" in phone:
        print(f"reality {rep.reality['level']} (seed {rep.reality['seed']}): phone {phone['true_offset_mm']:.1f} mm "
              f"from its nominal spot, found to {phone['position_error_mm']:.3f} mm, {phone['yaw_error_deg']:.3f} deg "
              f"yaw, {phone['height_error_mm']:.3f} mm height")
    return rep.to_json(), rep.failure is not None


def check_arguments(args) -> None:
    """What play can check before the game (ValueError saying what): the output paths and the options
    that only the robot's game takes."""
    from baxter2048.evaluate.records import check_output_path

    if args.terminal:
        for option, value, unset in (("--video", args.video, None), ("--faults", args.faults, 0.0),
                                     ("--reality", args.reality, "ideal"), ("--reality-seed", args.reality_seed, None)):
            if value != unset:
                raise ValueError(f"{option} is for the robot's game, not --terminal")
    check_output_path(args.json, "--json")
    check_output_path(args.video, "--video", (".mp4", ".gif"))
    if args.json and args.video and os.path.realpath(args.json) == os.path.realpath(args.video):
        raise ValueError(f"--json and --video are the same file ({args.json})")
    from baxter2048.evaluate.runner import check_agent

    check_agent(args.agent or ("expectimax" if args.terminal else "dqn"))  # before the world is built


def run(args) -> int:
    try:
        check_arguments(args)
    except (ValueError, FileNotFoundError) as exc:
        print(f"baxter2048 play: error: {exc}", file=sys.stderr)
        return 2
    if args.terminal:
        record, failed = play_terminal(args.agent or "expectimax", args.seed, args.max_moves, args.delay), False
    else:
        record, failed = play_robot(args.agent or "dqn", args.seed, args.max_moves, args.video, args.reality,
                                    args.reality_seed, args.faults)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(record, f, indent=1)
    return 130 if record.get("interrupted") else (1 if failed else 0)
