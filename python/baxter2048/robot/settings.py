"""What the robot loop may do before it gives up, and how it says that it gave up."""

from __future__ import annotations

from dataclasses import dataclass

from baxter2048.vision import CONFIDENCE_THRESHOLD


class RobotFailure(RuntimeError):
    """The robot could not go on (board unreadable, swipes keep failing, ...); says why and where."""


@dataclass
class RobotSettings:
    max_captures: int = 6          # captures per reading before giving up
    max_swipes: int = 4            # attempts at one move before giving up
    confidence: float = CONFIDENCE_THRESHOLD
    move_time_s: float = 0.45      # joint-space move back to the viewing pose
    settle_s: float = 0.15         # hold at the viewing pose before the picture
    recapture_shift_m: float = 0.004   # camera offset of a re-capture pose (random direction)
    recapture_tilt_rad: float = 0.02   # and tilt
    # Each direction is planned once, from the viewing pose, and reused: the arm starts every swipe
    # from (almost) the same state and the plan's feedback gains absorb the difference. A swipe the
    # camera says was missed is re-planned, warm-started, from the arm's actual state.
    replan_every_move: bool = False
    planner_threads: int = 2
    max_iterations: int = 15
