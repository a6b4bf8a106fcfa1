"""One robot game as the commands play it: the agent by name, the swipe plans shared by every game of
the process, an optional video."""

from __future__ import annotations

from baxter2048.robot.player import RobotPlayer
from baxter2048.robot.report import GameReport
from baxter2048.robot.settings import RobotSettings
from baxter2048.robot.video import VideoRecorder

SHARED_PLANS: dict[int, object] = {}  # per process: the four swipes are planned once


def play_game(agent_name: str = "dqn", seed: int = 0, max_moves: int = -1, video: str | None = None,
              progress: bool = True, settings: RobotSettings | None = None, share_plans: bool = True) -> GameReport:
    from baxter2048.policy import make_agent  # the policy's weights load only when a game is played

    agent = make_agent(agent_name, seed=seed)
    recorder = VideoRecorder(video) if video else None
    player = RobotPlayer(agent, seed=seed, agent_name=agent_name, settings=settings, video=recorder,
                         plans=SHARED_PLANS if share_plans else None)
    rep = player.play(max_moves=max_moves, progress=progress)
    if recorder is not None:
        recorder.write()
    return rep
