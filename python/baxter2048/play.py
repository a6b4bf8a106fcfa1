"""`baxter2048 play`: one game. With the robot loop built (baxter2048.robot) it is the end-to-end
robot game; `--terminal` (or a build without the robot) plays the game engine directly in the
terminal, drawing the board after every move."""

from __future__ import annotations

import json
import sys
import time


def add_arguments(p) -> None:
    p.add_argument("--agent", default=None, help="dqn | expectimax | expectimax:deep | random "
                   "(default: dqn on the robot, expectimax in the terminal)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-moves", type=int, default=-1)
    p.add_argument("--video", metavar="PATH", help="robot only: write an .mp4 or .gif")
    p.add_argument("--json", metavar="PATH", help="write the game's record as JSON")
    p.add_argument("--terminal", action="store_true", help="play the engine in the terminal, no robot")
    p.add_argument("--delay", type=float, default=0.0, help="terminal: seconds to pause after each move")


def play_terminal(agent_name: str, seed: int, max_moves: int = -1, delay: float = 0.0, out=None) -> dict:
    from baxter2048 import game
    from baxter2048.agents import make_agent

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


def run(args) -> int:
    robot = None
    if not args.terminal:
        try:
            from baxter2048 import robot
        except ModuleNotFoundError:
            print("play: the end-to-end robot loop is not part of this build yet; playing in the terminal",
                  file=sys.stderr)
    if robot is not None:
        return robot.play_command(args)
    record = play_terminal(args.agent or "expectimax", args.seed, args.max_moves, args.delay)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(record, f, indent=1)
    return 0
