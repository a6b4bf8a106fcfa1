"""One robot game as the commands play it: the agent by name, the world's reality by level and seed,
the faults' rate, an optional video."""

from __future__ import annotations

from baxter2048.reality import Reality, check_fault_rate
from baxter2048.robot.player import RobotPlayer
from baxter2048.robot.report import GameReport
from baxter2048.robot.settings import RobotSettings
from baxter2048.robot.video import VideoRecorder


def play_game(agent_name: str = "dqn", seed: int = 0, max_moves: int = -1, video: str | None = None,
              progress: bool = True, settings: RobotSettings | None = None, reality: str = "ideal",
              reality_seed: int | None = None, faults: float = 0.0) -> GameReport:
    """One game of `agent_name` on the game seeded `seed`, in a world drawn at reality level `reality`
    ("ideal", "nominal", "hard") from `reality_seed` (default: the game's seed), with a fault injected
    between two moves with probability `faults` (every class of faults.FAULT_CLASSES alike; ValueError
    naming a rate outside [0, 1]). A game that cannot go on has its report's `failure` say why."""
    from baxter2048.policy import make_agent  # the policy's weights load only when a game is played

    drawn = Reality.sample(reality, seed if reality_seed is None else reality_seed)
    if faults:
        drawn = drawn.with_faults(faults)
    else:
        check_fault_rate(faults)
    agent = make_agent(agent_name, seed=seed)
    recorder = VideoRecorder(video) if video else None
    player = RobotPlayer(agent, seed=seed, agent_name=agent_name, settings=settings, video=recorder, reality=drawn)
    rep = player.play(max_moves=max_moves, progress=progress)
    if recorder is not None:
        recorder.write()
    return rep
