"""Gymnasium environment "baxter2048/Baxter2048-v0": the robot end to end.

Observation: the hand-camera image (H x W x 3 uint8 RGB) taken at the viewing pose. Action:
Discrete(4), the swipe direction (0 up, 1 right, 2 down, 3 left), executed as an iLQR swipe of the
simulated arm; only the touchscreen's gesture changes the game. Reward: the score gained. `info`:
the true board, the board read from the image, the registered gesture, the peak touch force.
The episode ends when the true game is over (terminated) or after `max_moves` swipes (truncated).

In subprocesses, one world each:

    gymnasium.make_vec("baxter2048/Baxter2048-v0", num_envs=4, vectorization_mode="async",
                       vector_kwargs={"context": "spawn"})

("spawn" or "forkserver": a process that has rendered holds GL state that a forked child cannot use.)
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from baxter2048 import sim
from baxter2048.policy import RandomAgent
from baxter2048.robot import RobotPlayer


class Baxter2048Env(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None, max_moves: int = 2000, read_board: bool = True):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.max_moves = int(max_moves)
        self.read_board = read_board
        w, h = sim.HAND_CAMERA_SIZE
        self.observation_space = spaces.Box(0, 255, shape=(h, w, 3), dtype=np.uint8)
        self.action_space = spaces.Discrete(4)
        self._player = None
        self._plans: dict = {}  # swipe plans survive resets: every episode starts at the viewing pose

    def _observe(self):
        self._player.view()
        reading, rgb = self._player.look()
        return rgb, reading

    @property
    def _game(self):
        # An environment's reward, end and info are the world's: the true game, kept by the referee.
        return self._player.referee.game

    def _info(self, reading, registered=None, peak_force=0.0) -> dict:
        return {
            "true_board": self._game.board.copy(),
            "read_board": reading.values.copy() if reading.found else None,
            "read_confident": bool(reading.confident),
            "gesture": registered,
            "peak_force_n": float(peak_force),
            "max_tile": self._game.max_tile,
            "action_mask": np.array([a in self._game.legal_actions() for a in range(4)], np.int8),
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        game_seed = int(self.np_random.integers(2**31))
        self._player = RobotPlayer(RandomAgent(game_seed), seed=game_seed, agent_name="gymnasium", plans=self._plans)
        self._moves = 0
        rgb, reading = self._observe()
        return rgb, self._info(reading)

    def step(self, action):
        if self._player is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0..3 (0 up, 1 right, 2 down, 3 left), got {action!r}")
        score_before = self._game.score
        result, _ = self._player.swipe(int(action))
        self._moves += 1
        rgb, reading = self._observe()
        reward = float(self._game.score - score_before)
        terminated = self._game.over
        truncated = self._moves >= self.max_moves and not terminated
        return rgb, reward, terminated, truncated, self._info(reading, result.gesture, result.peak_force_n)

    def render(self):
        if self.render_mode == "rgb_array" and self._player is not None:
            return self._player.body.world.render(sim.OVERVIEW_CAMERA, 480, 360)
        return None

