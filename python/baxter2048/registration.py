"""The Gymnasium ids and their registration, light enough for `import baxter2048` to run it.

Both ids are registered by entry-point strings, so registering imports gymnasium alone: the C++ core,
the simulator and torch load only when `gymnasium.make` (or `make_vec`) builds an environment.

- "baxter2048/Game2048-v0": the game on the C++ engine (`baxter2048.envs.Game2048Env`); its vector
  entry point, `baxter2048.vector_env.Game2048VectorEnv`, steps all games in one C++ call:
  `gymnasium.make_vec(GAME_ENV_ID, num_envs=N, vectorization_mode="vector_entry_point")`.
- "baxter2048/Baxter2048-v0": the robot end to end (`baxter2048.robot_env.Baxter2048Env`).
"""

from __future__ import annotations

GAME_ENV_ID = "baxter2048/Game2048-v0"
BAXTER_ENV_ID = "baxter2048/Baxter2048-v0"
GAME_ENV_ENTRY_POINT = "baxter2048.envs:Game2048Env"
GAME_VECTOR_ENTRY_POINT = "baxter2048.vector_env:Game2048VectorEnv"
BAXTER_ENV_ENTRY_POINT = "baxter2048.robot_env:Baxter2048Env"


def register_envs() -> None:
    """Registers both ids with gymnasium (once; later calls do nothing). Also the "gymnasium.envs"
    entry point that pyproject declares, for the Gymnasium versions that read it."""
    import gymnasium as gym

    if GAME_ENV_ID not in gym.registry:
        gym.register(id=GAME_ENV_ID, entry_point=GAME_ENV_ENTRY_POINT, vector_entry_point=GAME_VECTOR_ENTRY_POINT)
    if BAXTER_ENV_ID not in gym.registry:
        gym.register(id=BAXTER_ENV_ID, entry_point=BAXTER_ENV_ENTRY_POINT)
