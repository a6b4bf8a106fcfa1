"""`baxter2048 play`: one game. By default the end-to-end robot game (camera, recognition, policy,
iLQR swipes on the simulated phone); `--terminal` plays the game engine directly in the terminal,
drawing the board after every move."""

from __future__ import annotations

import json
import sys
import time


def reality_level(text: str) -> str:
    """argparse type of --reality: a level of baxter2048.reality, or an error listing the levels."""
    import argparse

    from baxter2048.reality import LEVELS

    if text not in LEVELS:
        raise argparse.ArgumentTypeError(f"unknown reality level {text!r}: the levels are {', '.join(LEVELS)}")
    return text


def add_reality_arguments(p) -> None:
    """--reality and --reality-seed, as play, evaluate --robot and swipes take them."""
    p.add_argument("--reality", type=reality_level, default="ideal", metavar="LEVEL",
                   help="how the world differs from what the robot believes: ideal (none), nominal or hard "
                        "(baxter2048.reality)")
    p.add_argument("--reality-seed", type=int, default=None, metavar="SEED",
                   help="seed of the world's draw (default: the game's seed)")


def add_arguments(p) -> None:
    p.add_argument("--agent", default=None, help="dqn | expectimax | expectimax:deep | random "
                   "(default: dqn on the robot, expectimax in the terminal)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-moves", type=int, default=-1)
    p.add_argument("--video", metavar="PATH", help="robot only: write an .mp4 or .gif")
    p.add_argument("--json", metavar="PATH", help="write the game's record as JSON")
    p.add_argument("--terminal", action="store_true", help="play the engine in the terminal, no robot")
    p.add_argument("--delay", type=float, default=0.0, help="terminal: seconds to pause after each move")
    add_reality_arguments(p)


def play_terminal(agent_name: str, seed: int, max_moves: int = -1, delay: float = 0.0, out=None) -> dict:
    from baxter2048 import game
    from baxter2048.policy import make_agent

    out = out or sys.stdout
    agent = make_agent(agent_name, seed=seed)
    agent.reset()
    g = game.Game(seed)
    t0 = time.perf_counter()
    print(game.render_text(g.board, g.score), file=out)
    while not g.over and (max_moves < 0 or g.moves < max_moves):
        a = agent.act(g.board)
        g.step(a)
        print(f"\nmove {g.moves}: {game.ACTIONS[a]}", file=out)
        print(game.render_text(g.board, g.score), file=out)
        if delay:
            time.sleep(delay)
    record = {"seed": seed, "agent": agent_name, "max_tile": g.max_tile, "score": g.score,
              "moves_applied": g.moves, "reached_2048_at": g.reached_2048_at,
              "wall_s": time.perf_counter() - t0}
    print(f"\n{'game over' if g.over else 'stopped'}: max tile {g.max_tile}, score {g.score}, "
          f"{g.moves} moves", file=out)
    return record


def play_robot(agent_name: str, seed: int, max_moves: int = -1, video: str | None = None, reality: str = "ideal",
               reality_seed: int | None = None) -> tuple[dict, bool]:
    """(the game's report as JSON, failed): one robot game, its outcome printed."""
    from baxter2048 import robot  # MuJoCo, the renderer and torch: only for the robot game

    rep = robot.play_game(agent_name, seed, max_moves, video, reality=reality, reality_seed=reality_seed)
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


def run(args) -> int:
    if args.terminal:
        record, failed = play_terminal(args.agent or "expectimax", args.seed, args.max_moves, args.delay), False
    else:
        record, failed = play_robot(args.agent or "dqn", args.seed, args.max_moves, args.video, args.reality,
                                    args.reality_seed)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(record, f, indent=1)
    return 1 if failed else 0
