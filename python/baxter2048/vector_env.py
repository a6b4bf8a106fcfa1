"""The vector form of "baxter2048/Game2048-v0": N games stepped in one C++ call (`_core.game.GameBatch`).

    envs = gymnasium.make_vec("baxter2048/Game2048-v0", num_envs=1024, vectorization_mode="vector_entry_point")
    obs, info = envs.reset(seed=0)                  # obs: N x 4 x 4 uint8 exponents
    obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())

It is `SyncVectorEnv` of N `Game2048Env`s, step for step and value for value - the same games from the
same seeds (sub-environment i seeded with seed + i, each drawing its next game's seed from its own
generator the way `Game2048Env.reset` does), the same rewards, flags and info - without the Python loop.
Autoreset is Gymnasium's next-step mode: the step after a game ends starts the next one instead of
moving (its action is ignored; reward 0, terminated and truncated False). info holds, for every
sub-environment, "action_mask" (N x 4 int8), "max_tile", "score", "moves" and "moved", each with the
"_key" array of Gymnasium's vector info.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from baxter2048 import _core
from baxter2048.envs import MAX_EXPONENT, Game2048Env

_SEED_BLOCK = 64  # next-game seeds drawn from a sub-environment's generator at a time


class Game2048VectorEnv(VectorEnv):
    metadata = {"render_modes": Game2048Env.metadata["render_modes"], "render_fps": 4,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, max_episode_steps: int | None = None):
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.single_observation_space = spaces.Box(0, MAX_EXPONENT, shape=(4, 4), dtype=np.uint8)
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._batch = _core.game.GameBatch(self.num_envs, -1 if max_episode_steps is None else int(max_episode_steps))
        self._rngs: list[np.random.Generator] | None = None
        self._seeds = np.zeros((self.num_envs, _SEED_BLOCK), np.uint64)  # each row: its generator's next draws
        self._cursor = np.zeros(self.num_envs, np.int64)
        self._next_seed = np.zeros(self.num_envs, np.uint64)
        self._present = np.ones(self.num_envs, bool)
        self._present.flags.writeable = False  # every info key is present for every sub-environment
        self._last = None

    # -- seeds ------------------------------------------------------------------------------------
    def _refill(self, i: int) -> None:
        self._seeds[i] = self._rngs[i].integers(2**63, size=_SEED_BLOCK)
        self._cursor[i] = 0

    def _take(self, idx: np.ndarray) -> None:
        """Sub-environments idx used their next seed: move each on to the one after."""
        self._cursor[idx] += 1
        for i in idx[self._cursor[idx] == _SEED_BLOCK]:
            self._refill(int(i))
        self._next_seed[idx] = self._seeds[idx, self._cursor[idx]]

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        if options and "reset_mask" in options:
            raise ValueError("Game2048VectorEnv resets all sub-environments together (next-step autoreset "
                             "restarts each game by itself); options['reset_mask'] is not supported")
        if seed is None:
            seed = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            super().reset(seed=int(seed))
            seed = [int(seed) + i for i in range(self.num_envs)]
        if len(seed) != self.num_envs:
            raise ValueError(f"seed must be None, an int or a list of {self.num_envs} seeds, got {len(seed)}")
        if self._rngs is None:
            self._rngs = [None] * self.num_envs
        for i, s in enumerate(seed):
            # As Game2048Env.reset: a seed makes a new generator; None continues the old one (or starts
            # a random one the first time).
            if s is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(s)[0]
                self._refill(i)
        self._next_seed[:] = self._seeds[np.arange(self.num_envs), self._cursor]
        out = self._batch.reset(self._next_seed)
        self._take(np.arange(self.num_envs))
        self._last = out
        return out[0], self._infos(out)

    def step(self, actions):
        if self._last is None:
            raise RuntimeError("call reset() before step()")
        actions = np.asarray(actions)
        if actions.shape != (self.num_envs,):
            raise ValueError(f"actions must have shape ({self.num_envs},), one 0..3 a game, got {actions.shape}")
        out = self._batch.step(actions, self._next_seed)
        started = out[9]
        if started.any():
            self._take(np.flatnonzero(started))
        self._last = out
        return out[0], out[1], out[2], out[3], self._infos(out)

    def _infos(self, out) -> dict[str, Any]:
        _, _, _, _, mask, score, moves, max_tile, moved, _ = out
        p = self._present
        return {"action_mask": mask, "_action_mask": p, "score": score, "_score": p, "moves": moves,
                "_moves": p, "max_tile": max_tile, "_max_tile": p, "moved": moved, "_moved": p}

    def render(self):
        """One frame a sub-environment: the phone's screen ("rgb_array") or the board as text ("ansi")."""
        if self._last is None or self.render_mode is None:
            return None
        from baxter2048 import display, game  # PIL and the font: only for rendering

        boards = np.where(self._last[0] > 0, np.left_shift(1, self._last[0].astype(np.int64)), 0)
        scores = self._last[5]
        if self.render_mode == "ansi":
            return tuple(game.render_text(b, int(s)) for b, s in zip(boards, scores))
        over = ~self._last[4].any(axis=1)
        return tuple(display.draw(b, int(s), over=bool(o)) for b, s, o in zip(boards, scores, over))
