"""Gymnasium environments.

- "baxter2048/Game2048-v0": the game on the C++ engine. Observation: the board as 4x4 tile exponents
  (uint8, 0 = empty, 1 = 2, ..., 15 = 32768); action: Discrete(4) (0 up, 1 right, 2 down, 3 left);
  reward: the score gained by the move; terminated when no move changes the board. A move that does
  not change the board is a no-op (reward 0, info["moved"] False); info["action_mask"] says which
  moves are legal. `OneHotBoard` turns the observation into the DQN's 17 x 16 one-hot.
- "baxter2048/Baxter2048-v0": the robot end to end (camera, recognition, swipes), in
  `baxter2048.robot_env`. It is registered by its entry point's name only, so importing this module
  (or making Game2048-v0) never imports the simulator.

Importing this module registers both (`register_envs()` is idempotent). Gymnasium 1.x no longer reads
the "gymnasium.envs" entry point that pyproject declares, so a user either imports baxter2048.envs
first or names the module in the id: gymnasium.make("baxter2048.envs:baxter2048/Game2048-v0").
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from baxter2048 import game

GAME_ENV_ID = "baxter2048/Game2048-v0"
BAXTER_ENV_ID = "baxter2048/Baxter2048-v0"
# A string entry point: gymnasium.make imports the module, registering does not.
BAXTER_ENV_ENTRY_POINT = "baxter2048.robot_env:Baxter2048Env"
MAX_EXPONENT = 16  # 65536: the observation space's bound (the engine itself stops at 32768)


class Game2048Env(gym.Env):
    """2048 on the C++ engine; the episode's game is seeded from the env's np_random (reset(seed=...))."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.observation_space = spaces.Box(0, MAX_EXPONENT, shape=(4, 4), dtype=np.uint8)
        self.action_space = spaces.Discrete(4)
        self._game: game.Game | None = None

    def _observation(self) -> np.ndarray:
        bits = np.array([self._game.bits], np.uint64)
        return game.exponents_bits(bits)[0].reshape(4, 4).copy()

    def _info(self, moved: bool = True) -> dict:
        mask = game.legal_mask_bits(np.array([self._game.bits], np.uint64))[0].astype(np.int8)
        return {
            "max_tile": self._game.max_tile,
            "action_mask": mask,
            "score": self._game.score,
            "moves": self._game.moves,
            "moved": moved,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._game = game.Game(int(self.np_random.integers(2**63)))
        return self._observation(), self._info()

    def step(self, action):
        if self._game is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0..3 (0 up, 1 right, 2 down, 3 left), got {action!r}")
        moved, gain = self._game.step(int(action))
        terminated = self._game.over
        return self._observation(), float(gain), terminated, False, self._info(moved)

    def render(self):
        if self.render_mode == "ansi" and self._game is not None:
            return game.render_text(self._game.board, self._game.score)
        return None


class OneHotBoard(gym.ObservationWrapper):
    """Exponent board -> the paper's bitmap: float32[17, 16], row v = the cells holding 2^v (v = 0: empty)."""

    def __init__(self, env: gym.Env, num_values: int = MAX_EXPONENT + 1):
        super().__init__(env)
        self.num_values = num_values
        self.observation_space = spaces.Box(0.0, 1.0, shape=(num_values, 16), dtype=np.float32)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        out = np.zeros((self.num_values, 16), np.float32)
        out[observation.reshape(16).astype(np.int64), np.arange(16)] = 1.0
        return out


def register_envs() -> None:
    """Registers the environments with gymnasium (once; later calls do nothing)."""
    if GAME_ENV_ID not in gym.registry:
        gym.register(id=GAME_ENV_ID, entry_point=Game2048Env)
    if BAXTER_ENV_ID not in gym.registry:
        gym.register(id=BAXTER_ENV_ID, entry_point=BAXTER_ENV_ENTRY_POINT)


register_envs()
