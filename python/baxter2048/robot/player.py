"""The robot plays one game: hand camera -> board reading -> policy -> iLQR swipe -> touchscreen -> game.

One move of `RobotPlayer`:
  1. move the arm to the viewing pose (a smooth joint trajectory through the world's servos) and let
     it settle;
  2. render the hand camera and read the board; if the board is not found or any tile is below the
     confidence threshold, re-capture from a slightly different pose (the camera pose shifted a few mm
     and tilted a little, by IK), at most `max_captures` times, then fail clearly;
  3. verify: the reading must be a legal successor of the previous reading under the previous action
     (the slid board plus one new 2 or 4). A reading equal to the previous one means the swipe was
     missed: swipe again. Anything else is re-captured;
  4. the policy picks a legal action on the *read* board;
  5. the iLQR swipe for that direction (planned once per direction from the viewing pose, then
     warm-started from the arm's actual state) is executed in MuJoCo with its feedback gains; the
     touchscreen turns the contacts into a gesture, which alone steps the game and redraws the phone.

The loop decides on what the robot reads. The true game is read by the `Referee` alone, for the report.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from baxter2048 import game as game_mod
from baxter2048 import sim
from baxter2048.robot.body import Body
from baxter2048.robot.referee import Referee
from baxter2048.robot.report import GameReport
from baxter2048.robot.settings import RobotFailure, RobotSettings
from baxter2048.stats import FirstReach
from baxter2048.vision import BoardReader, BoardReading, default_reader


# ---------------------------------------------------------------------- reading checks (the game's rules)
def legal_successors(prev: np.ndarray, action: int) -> tuple[np.ndarray, bool]:
    """(slid board, moved) for a board and an action."""
    after, _ = game_mod.slide(prev, action)
    return after, not np.array_equal(after, prev)


def terminal_successors(prev: np.ndarray, action: int) -> tuple[int, int]:
    """(terminal, total): how many of the boards (prev, action) can lead to (any empty cell of the
    slid board, a 2 or a 4) have no legal move."""
    after, moved = legal_successors(prev, action)
    if not moved:
        return 0, 0
    terminal = total = 0
    for r, c in np.argwhere(after == 0):
        for v in (2, 4):
            b = after.copy()
            b[r, c] = v
            total += 1
            terminal += not game_mod.legal_actions(b)
    return terminal, total


def is_successor(prev: np.ndarray, action: int, reading: np.ndarray) -> bool:
    """Is `reading` the board `prev` slid by `action` with one new 2 or 4 in an empty cell?"""
    after, moved = legal_successors(prev, action)
    if not moved:
        return False
    diff = reading != after
    if diff.sum() != 1:
        return False
    r, c = np.argwhere(diff)[0]
    return after[r, c] == 0 and reading[r, c] in (2, 4)


# ---------------------------------------------------------------------- the player
class RobotPlayer:
    """One robot, one phone, one game. `agent` has reset() and act(board) -> action."""

    def __init__(self, agent, seed: int = 0, agent_name: str = "agent", settings: RobotSettings | None = None,
                 reader: BoardReader | None = None, video=None, plans: dict | None = None):
        self.settings = settings or RobotSettings()
        self.agent = agent
        self.agent_name = agent_name
        self.seed = seed
        self.report = GameReport(seed=seed, agent=agent_name)
        # The world: the phone's game inside the simulator. Only the referee holds the game.
        game = game_mod.Game(seed)
        world = sim.World(game=game)
        self.referee = Referee(game, world, self.report)
        self.reader = reader or default_reader()
        self.body = Body(world, self.settings, rng=np.random.default_rng(seed ^ 0x0B0), plans=plans,
                         timings=self.report.time_split_s, video=video)

    # ------------------------------------------------------------------ perception
    def look(self) -> tuple[BoardReading, np.ndarray]:
        """(reading, image): one hand-camera picture from where the arm is, read."""
        rgb = self.body.capture()
        t0 = time.perf_counter()
        reading = self.reader.read(np.ascontiguousarray(rgb[..., ::-1]))
        self.report.time_split_s["vision"] += time.perf_counter() - t0
        return reading, rgb

    def view(self, q: np.ndarray | None = None) -> None:
        """Moves the arm to the viewing pose (or to q) and lets it settle."""
        self.referee.arm_moved(self.body.move_to(self.body.view_q if q is None else q))

    def read_confident(self, prev: np.ndarray | None = None, action: int | None = None) -> tuple[BoardReading, int]:
        """(reading, captures): captures until the reading is usable. Without a previous board: every
        cell confident. After a swipe (prev, action): either the confident reading equals prev (the swipe
        was missed), or it is a legal successor of (prev, action) in which every low-confidence cell is
        one the game's rules fix (a cell of the slid board, not the new tile's cell, which must be read
        confidently)."""
        s = self.settings
        rep = self.report
        last = "no capture"
        slid = legal_successors(prev, action)[0] if prev is not None else None
        for attempt in range(s.max_captures):
            if attempt > 0:
                rep.retries["capture"] += 1
                self.view(self.body.recapture_q())
            else:
                self.view()
            reading, _ = self.look()
            captures = attempt + 1
            if not reading.found:
                last = f"board not found ({reading.reason})"
                continue
            uncertain = reading.confidence < s.confidence
            if prev is not None and np.array_equal(reading.values, prev) and not uncertain.any():
                return reading, captures
            if prev is not None and is_successor(prev, action, reading.values):
                spawn_cell = reading.values != slid
                if not (uncertain & spawn_cell).any():
                    if uncertain.any():
                        rep.model_assisted_reads += 1
                    return reading, captures
                last = "the new tile's cell is read with low confidence"
                continue
            if uncertain.any():
                cells = [f"({r},{c})" for r, c in np.argwhere(uncertain)]
                last = f"low confidence on cells {' '.join(cells)}"
                continue
            if prev is None:
                return reading, captures
            if any(is_successor(prev, a, reading.values) for a in range(4) if a != action):
                # Confidently read and legal, but for another direction: the touchscreen registered a
                # different gesture. The camera is the truth; the report counts it.
                rep.wrong_gestures += 1
                return reading, captures
            last = "reading is not a legal successor of the previous board and move"
        raise RobotFailure(f"move {rep.moves_applied + 1}: no usable reading after {s.max_captures} "
                           f"captures: {last}")

    # ------------------------------------------------------------------ action
    def swipe(self, action: int, fresh: bool = False):
        """(control.SwipeResult, solve seconds) of one swipe for `action`."""
        result, solve = self.body.swipe(action, fresh)
        self.referee.swiped(result)
        return result, solve

    # ------------------------------------------------------------------ the game
    def play(self, max_moves: int = -1, progress: bool = True) -> GameReport:
        rep = self.report
        reach = FirstReach()
        t_start = time.perf_counter()
        self.referee.start()
        self.agent.reset()
        try:
            reading, _ = self.read_confident()
            board = reading.values
            while max_moves < 0 or rep.moves_applied < max_moves:
                legal = game_mod.legal_actions(board)
                if not legal:
                    rep.ended = "game over (the read board has no legal move)"
                    break
                self.referee.begin_move(board)
                t0 = time.perf_counter()
                action = int(self.agent.act(board))
                rep.time_split_s["policy"] += time.perf_counter() - t0
                if action not in legal:
                    raise RobotFailure(f"agent chose illegal action {action} on the read board")
                board = self._move(board, action)
                rep.moves_applied += 1
                if board is None:
                    break
                reach.update(int(board.max()), rep.moves_applied)  # of the read board: the robot's own count
                if progress:
                    print(f"\rmove {rep.moves_applied:4d}  max tile {int(board.max()):5d}  "
                          f"retries capture {rep.retries['capture']} swipe {rep.retries['swipe']}  "
                          f"{rep.moves_applied / (time.perf_counter() - t_start):.2f} moves/s",
                          end="", file=sys.stderr, flush=True)
        except RobotFailure as exc:
            rep.failure = str(exc)
        finally:
            if progress:
                print(file=sys.stderr)
        rep.first_reach = reach.as_json()
        self.referee.finish()
        rep.wall_s = time.perf_counter() - t_start
        return rep

    def _move(self, board: np.ndarray, action: int) -> np.ndarray | None:
        """Swipes `action` until the camera sees the board change; returns the new reading, or None when
        the move ended the game as far as the robot can tell."""
        captures = 0
        swipes = 0
        while True:
            swipes += 1
            result, solve = self.swipe(action, fresh=swipes > 1)
            try:
                reading, n = self.read_confident(board, action)
            except RobotFailure:
                if terminal_successors(board, action)[0] > 0:
                    # The move can have ended the game, and the screen has become unreadable: it shows
                    # the game-over overlay, which washes the tiles out (the classifier is not made to
                    # read through it). Any other outcome leaves a readable board.
                    self.referee.end_move(board, action, result, solve, captures, swipes)
                    self.report.ended = "game over (inferred: the last move can end it; the screen is unreadable)"
                    self.referee.inferred_game_over()
                    return None
                raise
            captures += n
            if not np.array_equal(reading.values, board):
                self.referee.end_move(board, action, result, solve, captures, swipes)
                return reading.values  # the move happened
            if swipes >= self.settings.max_swipes:
                raise RobotFailure(f"move {self.report.moves_applied + 1}: {game_mod.ACTIONS[action]} swipe "
                                   f"not registered after {swipes} attempts")
            self.report.retries["swipe"] += 1
