"""The robot that plays 2048 on the simulated phone, end to end.

- `body`: what the loop does to the world (viewing and re-capture poses, the hand camera, swipes);
- `model`: `RobotModel`, the robot's own nominal world with the phone where it believes it is, and
  `BoardGeometry` (the board on the glass);
- `localize`: `Localizer`, finding the phone (camera views, `camera_fit`, and `touch`: feeling the glass);
- `player`: `RobotPlayer`, the read-verify-act loop;
- `recovery`: `Recovery`, noticing what went wrong from what the robot senses (a lost frame, a board
  that moved, a swipe the board ignored, a board that moved twice, a lagging joint) and recovering;
- `reading`: the reading checks of the game's rules (`is_successor`, `repeated_successor`) and `fuse`;
- `referee`: the one place that reads the world's ground truth, for the report only;
- `report`: `GameReport` and `MoveRecord`, what `play --json` writes;
- `video`: `VideoRecorder`;
- `episode`: `play_game`, one game as the commands play it.
"""

from baxter2048.robot.body import Body, min_jerk
from baxter2048.robot.episode import play_game
from baxter2048.robot.localize import Localizer, PhoneEstimate
from baxter2048.robot.model import BoardGeometry, RobotModel
from baxter2048.robot.player import RobotPlayer
from baxter2048.robot.reading import fuse, is_successor, legal_successors, repeated_successor, terminal_successors
from baxter2048.robot.recovery import Notice, Recovery, RecoverySettings
from baxter2048.robot.referee import Referee
from baxter2048.robot.report import GameReport, MoveRecord
from baxter2048.robot.settings import LocalizeSettings, RobotFailure, RobotSettings, TouchSettings
from baxter2048.robot.video import VideoRecorder

__all__ = ["Body", "BoardGeometry", "GameReport", "LocalizeSettings", "Localizer", "MoveRecord", "Notice",
           "PhoneEstimate", "Recovery", "RecoverySettings", "Referee", "RobotFailure", "RobotModel", "RobotPlayer",
           "RobotSettings", "TouchSettings", "VideoRecorder", "fuse", "is_successor", "legal_successors",
           "min_jerk", "play_game", "repeated_successor", "terminal_successors"]
