"""The Gymnasium environment baxter2048/Baxter2048-v0 (the robot end to end): the env checker, and
the environment built in subprocesses by Gymnasium's AsyncVectorEnv."""

import warnings

import gymnasium as gym
import numpy as np
from baxter2048 import envs
from gymnasium.utils.env_checker import check_env


def test_passes_the_env_checker():
    env = gym.make(envs.BAXTER_ENV_ID, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # The checker's findings are UserWarnings (gymnasium.logger.warn); none may be raised.
    assert [str(w.message) for w in caught if issubclass(w.category, UserWarning)] == []
    frame = env.unwrapped.render()
    assert frame.ndim == 3 and frame.dtype == np.uint8
    env.close()


def test_builds_in_subprocesses_with_async_vector_env():
    # "spawn": a process that already rendered (this one) cannot fork its GL state into a child.
    vec = gym.make_vec(envs.BAXTER_ENV_ID, num_envs=2, vectorization_mode="async",
                       vector_kwargs={"context": "spawn"})
    try:
        vec.reset_async(seed=0)
        obs, info = vec.reset_wait(timeout=300)
        assert obs.shape == (2, *vec.single_observation_space.shape) and obs.dtype == np.uint8
        assert info["true_board"].shape == (2, 4, 4)
        # One swipe each, to the right and to the left: the touchscreen registers each as its gesture.
        vec.step_async(np.array([1, 3]))
        obs, reward, terminated, truncated, info = vec.step_wait(timeout=300)
        assert list(info["gesture"]) == ["right", "left"]
        assert not terminated.any() and not truncated.any()
    finally:
        vec.close()
