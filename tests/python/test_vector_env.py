"""The native vector form of baxter2048/Game2048-v0: SyncVectorEnv of the single env, without the loop."""

import gymnasium as gym
import numpy as np
import pytest
from baxter2048 import envs, vector_env
from gymnasium.vector import AutoresetMode


def make_pair(num_envs, **kwargs):
    native = gym.make_vec(envs.GAME_ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec(envs.GAME_ENV_ID, num_envs=num_envs, vectorization_mode="sync", **kwargs)
    return native, sync


def assert_same(a, b, what):
    assert type(a) is type(b), what
    if isinstance(a, dict):
        assert a.keys() == b.keys(), what
        for k in a:
            assert_same(a[k], b[k], f"{what}[{k!r}]")
    else:
        assert a.dtype == b.dtype and np.array_equal(a, b), f"{what}: {a!r} != {b!r}"


@pytest.mark.parametrize("max_episode_steps, seed_block", [(None, None), (40, 2)])
def test_steps_are_sync_vector_env_of_the_single_env_value_for_value(max_episode_steps, seed_block, monkeypatch):
    if seed_block:  # each sub-environment's next-game seeds drawn 2 at a time: many refills of the block
        monkeypatch.setattr(vector_env, "_SEED_BLOCK", seed_block)
    kwargs = {} if max_episode_steps is None else {"max_episode_steps": max_episode_steps}
    native, sync = make_pair(6, **kwargs)
    assert isinstance(native.unwrapped, vector_env.Game2048VectorEnv)
    assert native.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert native.single_observation_space == sync.single_observation_space
    assert native.action_space == sync.action_space
    for name, a, b in zip(("obs", "info"), native.reset(seed=11), sync.reset(seed=11)):
        assert_same(a, b, f"reset {name}")
    rng = np.random.default_rng(0)
    ended = 0
    for t in range(1500):
        actions = rng.integers(4, size=6)
        out_native, out_sync = native.step(actions), sync.step(actions)
        for name, a, b in zip(("obs", "reward", "terminated", "truncated", "info"), out_native, out_sync):
            assert_same(a, b, f"step {t} {name}")
        assert native.observation_space.contains(out_native[0])
        ended += int(out_native[2].sum() + out_native[3].sum())
    assert ended > 20  # many games ended and were started again (random play ends one every ~120 moves)
    # Seeds as a list, and unseeded resets that continue each sub-environment's generator.
    for seed in ([3, 1, 4, 1, 5, 9], None):
        for name, a, b in zip(("obs", "info"), native.reset(seed=seed), sync.reset(seed=seed)):
            assert_same(a, b, f"reset({seed}) {name}")


def test_the_step_after_a_game_ends_starts_the_next_and_ignores_its_action():
    native = gym.make_vec(envs.GAME_ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    obs, info = native.reset(seed=0)
    rng = np.random.default_rng(1)
    while True:
        obs, reward, terminated, truncated, info = native.step(rng.integers(4, size=2))
        if terminated.any():
            break
    i = int(np.flatnonzero(terminated)[0])
    assert not info["action_mask"][i].any()
    obs, reward, terminated, truncated, info = native.step(np.array([0, 0]))
    assert np.count_nonzero(obs[i]) == 2 and reward[i] == 0.0 and not terminated[i] and not truncated[i]
    assert info["score"][i] == 0 and info["moves"][i] == 0 and info["action_mask"][i].any()


def test_bad_actions_and_early_steps_are_rejected_with_their_reason():
    native = gym.make_vec(envs.GAME_ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    with pytest.raises(RuntimeError, match="reset"):
        native.step(np.zeros(3, np.int64))
    native.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        native.step(np.zeros(4, np.int64))
    with pytest.raises(ValueError, match="game 2's action 4"):
        native.step(np.array([0, 1, 4]))
    with pytest.raises(ValueError, match="num_envs"):
        vector_env.Game2048VectorEnv(num_envs=0)


def test_renders_one_frame_a_game():
    native = gym.make_vec(envs.GAME_ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                          render_mode="rgb_array")
    native.reset(seed=5)
    frames = native.render()
    single = envs.Game2048Env(render_mode="rgb_array")
    single.reset(seed=6)  # the second sub-environment's seed
    assert len(frames) == 2 and frames[0].dtype == np.uint8 and frames[0].ndim == 3
    assert np.array_equal(frames[1], single.render())
