"""The referee: the one place of the robot's code that reads the world's ground truth - the game's
board, score, max tile and end, the simulator's clock and its touch log. It only writes the report's
columns of truth (MoveRecord.true_board and .registered, misreads_applied, unsafe_touches, max_tile,
score, sim_s, game_over_inferred_correctly); nothing it reads flows back into the loop's decisions.
"""

from __future__ import annotations

import numpy as np

from baxter2048.robot.report import GameReport, MoveRecord


class Referee:
    def __init__(self, game, world, report: GameReport):
        self.game = game
        self.world = world
        self.report = report
        self._true_board: np.ndarray | None = None
        self._sim_start = 0.0

    def start(self) -> None:
        """The game starts now (the simulated time counts from here)."""
        self._sim_start = self.world.time

    def begin_move(self, read_board: np.ndarray) -> None:
        """Before the robot acts on `read_board`: note the true board, and count a misread it acts on."""
        self._true_board = self.game.board.copy()
        if not np.array_equal(self._true_board, read_board):
            self.report.misreads_applied += 1

    def end_move(self, read_board: np.ndarray, action: int, result, solve_s: float, captures: int,
                 swipes: int) -> None:
        """The move's record: what the robot read and did beside the truth and what the screen registered."""
        self.report.moves.append(MoveRecord(true_board=self._true_board.tolist(), read_board=read_board.tolist(),
                                            action=action, registered=result.gesture,
                                            peak_force_n=float(result.peak_force_n), solve_s=float(solve_s),
                                            captures=captures, swipes=swipes))

    def arm_moved(self, touches) -> None:
        """Touches of a joint move (sim.Touch): count the unsafe ones."""
        self.report.unsafe_touches += sum(1 for t in touches if t.unsafe)

    def swiped(self, result) -> None:
        """Touches of a swipe (the touchscreen's log in a control.SwipeResult): count the unsafe ones."""
        self.report.unsafe_touches += sum(1 for t in result.touches if t.unsafe)

    def inferred_game_over(self) -> None:
        """The robot concluded the game is over without seeing it: was it?"""
        self.report.game_over_inferred_correctly = bool(self.game.over)

    def finish(self) -> None:
        """The game's true score and max tile, and the simulated time it took."""
        self.report.max_tile = self.game.max_tile
        self.report.score = self.game.score
        self.report.sim_s = self.world.time - self._sim_start
