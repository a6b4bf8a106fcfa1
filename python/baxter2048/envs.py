"""Gymnasium environments.

- "baxter2048/Game2048-v0": the game on the C++ engine. Observation: the board as 4x4 tile exponents
  (uint8, 0 = empty, 1 = 2, ..., 15 = 32768); action: Discrete(4) (0 up, 1 right, 2 down, 3 left);
  reward: the score gained by the move; terminated when no move changes the board. A move that does
  not change the board is a no-op (reward 0, info["moved"] False); info["action_mask"] says which
  moves are legal. render_mode "rgb_array" draws the phone's screen (`baxter2048.display`), "ansi"
  the board as text. `OneHotBoard` turns the observation into the DQN's 17 x 16 one-hot.
  Its vector form, `gymnasium.make_vec(GAME_ENV_ID, num_envs=N, vectorization_mode="vector_entry_point")`,
  is `baxter2048.vector_env.Game2048VectorEnv`: the same games, all N stepped in one C++ call.
- "baxter2048/Baxter2048-v0": the robot end to end (camera, recognition, swipes), in
  `baxter2048.robot_env`.

`import baxter2048` registers both ids (`baxter2048.registration`), so the Gymnasium idiom works:

    import gymnasium as gym, baxter2048
    gym.register_envs(baxter2048)
    env = gym.make("baxter2048/Game2048-v0", render_mode="rgb_array")
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from baxter2048 import game
from baxter2048.registration import BAXTER_ENV_ENTRY_POINT, BAXTER_ENV_ID, GAME_ENV_ID, register_envs

__all__ = ["BAXTER_ENV_ENTRY_POINT", "BAXTER_ENV_ID", "GAME_ENV_ID", "Game2048Env", "OneHotBoard", "register_envs"]

MAX_EXPONENT = 16  # 65536: the observation space's bound (the engine itself stops at 32768)


class Game2048Env(gym.Env):
    """2048 on the C++ engine; the episode's game is seeded from the env's np_random (reset(seed=...))."""

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}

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
        """"rgb_array": the phone's screen, H x W x 3 uint8 RGB; "ansi": the board as text."""
        if self._game is None or self.render_mode is None:
            return None
        if self.render_mode == "ansi":
            return game.render_text(self._game.board, self._game.score)
        from baxter2048 import display  # PIL and the font: only for rendering

        return display.draw_game(self._game)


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
