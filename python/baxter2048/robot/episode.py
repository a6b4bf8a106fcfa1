"""One robot game as the commands play it: the agent by name, the world's reality by level and seed,
an optional video."""

from __future__ import annotations

from baxter2048.reality import Reality
from baxter2048.robot.player import RobotPlayer
from baxter2048.robot.report import GameReport
from baxter2048.robot.settings import RobotSettings
from baxter2048.robot.video import VideoRecorder


def play_game(agent_name: str = "dqn", seed: int = 0, max_moves: int = -1, video: str | None = None,
              progress: bool = True, settings: RobotSettings | None = None, reality: str = "ideal",
              reality_seed: int | None = None) -> GameReport:
    """One game of `agent_name` on the game seeded `seed`, in a world drawn at reality level `reality`
    ("ideal", "nominal", "hard") from `reality_seed` (default: the game's seed)."""
    from baxter2048.policy import make_agent  # the policy's weights load only when a game is played

    drawn = Reality.sample(reality, seed if reality_seed is None else reality_seed)
    agent = make_agent(agent_name, seed=seed)
    recorder = VideoRecorder(video) if video else None
    player = RobotPlayer(agent, seed=seed, agent_name=agent_name, settings=settings, video=recorder, reality=drawn)
    rep = player.play(max_moves=max_moves, progress=progress)
    if recorder is not None:
        recorder.write()
    return rep
