"""The Gymnasium environment baxter2048/Game2048-v0 and its one-hot wrapper."""

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from baxter2048 import envs, game
from gymnasium.utils.env_checker import check_env


def test_registered_and_passes_the_env_checker():
    env = gym.make(envs.GAME_ENV_ID)
    assert env.spec.id == "baxter2048/Game2048-v0"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker warns about anything doubtful: make that a failure
        check_env(env.unwrapped)
    env.close()


def test_rgb_array_renders_the_phone_screen_and_passes_the_env_checker():
    from baxter2048 import display

    env = gym.make(envs.GAME_ENV_ID, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.reset(seed=4)
    frame = env.render()
    w, h = display.LAYOUT.size_px
    assert frame.shape == (h, w, 3) and frame.dtype == np.uint8
    assert np.array_equal(frame, display.draw_game(env.unwrapped._game))


def test_importing_the_package_registers_both_ids_and_loads_nothing_heavy():
    # The Gymnasium idiom (ALE, Gymnasium-Robotics): import the package, register_envs(package), make.
    code = ("import sys, gymnasium as gym, baxter2048; gym.register_envs(baxter2048); "
            "ids = [i for i in ('baxter2048/Game2048-v0', 'baxter2048/Baxter2048-v0') if i in gym.registry]; "
            "heavy = [m for m in ('baxter2048._core', 'baxter2048.envs', 'torch', 'cv2', 'PIL', 'matplotlib') "
            "if m in sys.modules]; "
            "print(len(ids), heavy, type(gym.make('baxter2048/Game2048-v0').unwrapped).__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "2 [] Game2048Env"


def test_make_by_module_name_registers_without_a_prior_import():
    env = gym.make("baxter2048.envs:baxter2048/Game2048-v0")
    assert isinstance(env.unwrapped, envs.Game2048Env)


def test_register_envs_is_idempotent_and_the_robot_env_is_lazy():
    envs.register_envs()
    envs.register_envs()
    assert envs.GAME_ENV_ID in gym.registry and envs.BAXTER_ENV_ID in gym.registry
    # Registering the robot environment, and making the game's, import neither the robot nor the simulator.
    code = ("import sys, gymnasium as gym, baxter2048.envs as e; gym.make(e.GAME_ENV_ID).reset(seed=0); "
            "print(e.BAXTER_ENV_ID in gym.registry, sorted(m for m in sys.modules "
            "if m.startswith(('baxter2048.robot', 'baxter2048.sim'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "[]"]


def test_observation_reward_info_follow_the_game():
    env = envs.Game2048Env()
    obs, info = env.reset(seed=3)
    assert obs.shape == (4, 4) and obs.dtype == np.uint8 and env.observation_space.contains(obs)
    assert np.count_nonzero(obs) == 2 and info["max_tile"] in (2, 4)
    total = 0.0
    for _ in range(10_000):
        mask = info["action_mask"]
        assert mask.shape == (4,) and mask.any()
        action = int(np.flatnonzero(mask)[0])
        before = np.where(obs > 0, 2 ** obs.astype(np.int64), 0)
        after, gain = game.slide(before, action)
        obs, reward, terminated, truncated, info = env.step(action)
        assert reward == gain and info["moved"] and not truncated
        total += reward
        values = np.where(obs > 0, 2 ** obs.astype(np.int64), 0)
        assert np.count_nonzero(values - after) == 1  # exactly the spawned tile differs
        assert info["max_tile"] == values.max() and info["score"] == total
        if terminated:
            assert not info["action_mask"].any()
            break
    assert terminated


def test_illegal_action_is_a_no_op_and_bad_actions_are_rejected():
    env = envs.Game2048Env()
    obs, info = env.reset(seed=0)
    while info["action_mask"].all():
        obs, _, _, _, info = env.step(int(np.flatnonzero(info["action_mask"])[0]))
    illegal = int(np.flatnonzero(info["action_mask"] == 0)[0])
    obs2, reward, terminated, _, info2 = env.step(illegal)
    assert np.array_equal(obs, obs2) and reward == 0.0 and not info2["moved"] and not terminated
    with pytest.raises(ValueError, match="0..3"):
        env.step(7)
    with pytest.raises(RuntimeError, match="reset"):
        envs.Game2048Env().step(0)


def rollout(env, seed, n=60):
    obs, info = env.reset(seed=seed)
    trace = [obs.copy()]
    rng = np.random.default_rng(0)
    for _ in range(n):
        legal = np.flatnonzero(info["action_mask"])
        if not len(legal):
            break
        obs, *_, info = env.step(int(rng.choice(legal)))
        trace.append(obs.copy())
    return np.array(trace)


def test_seeded_through_reset():
    env = envs.Game2048Env()
    a, b, c = rollout(env, 42), rollout(env, 42), rollout(env, 43)
    assert np.array_equal(a, b)
    assert not np.array_equal(a[: len(c)], c[: len(a)])
    # unseeded resets continue the seeded stream: reproducible too
    env1, env2 = envs.Game2048Env(), envs.Game2048Env()
    env1.reset(seed=9)
    env2.reset(seed=9)
    assert np.array_equal(env1.reset()[0], env2.reset()[0])


def test_one_hot_wrapper_gives_the_papers_bitmap():
    env = envs.OneHotBoard(envs.Game2048Env())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the checker notes that a wrapper is applied; that is the point
        check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (17, 16) and obs.dtype == np.float32
    assert np.array_equal(obs.sum(axis=0), np.ones(16))  # one value a cell
    raw = env.unwrapped._observation().reshape(16)
    assert np.array_equal(obs.argmax(axis=0), raw)
