"""End to end: the robot plays from camera pixels to stylus contacts until a 64 tile or 40 moves."""

import numpy as np
import pytest
from baxter2048 import game, policy, robot


@pytest.fixture(scope="module")
def episode():
    rep = robot.play_game("expectimax", seed=3, max_moves=40, progress=False,
                          settings=robot.RobotSettings())
    return rep


def test_robot_episode_has_no_misread_no_unsafe_touch_and_no_failure(episode):
    assert episode.failure is None, episode.failure
    assert episode.misreads_applied == 0
    assert episode.unsafe_touches == 0
    assert episode.moves_applied == 40 or episode.max_tile >= 64
    for m in episode.moves:
        assert m.read_board == m.true_board
        assert m.registered == game.ACTIONS[m.action]
        assert 0.05 < m.peak_force_n < 5.0


def test_robot_game_is_the_simulator_game_on_the_same_seed(episode):
    # The robot saw every board right and every swipe registered, so the game must be the one the
    # agent plays on the engine directly with the same seed.
    g, ex = game.Game(3), policy.Expectimax()
    for m in episode.moves:
        assert np.array_equal(g.board, np.array(m.true_board))
        assert ex.act(g.board) == m.action
        g.step(m.action)
    assert g.score == episode.score and g.max_tile == episode.max_tile


def test_successor_check_rejects_inconsistent_readings():
    prev = np.array([[2, 2, 0, 0], [0] * 4, [0] * 4, [0] * 4])
    ok = np.array([[4, 0, 0, 2], [0] * 4, [0] * 4, [0] * 4])
    assert robot.is_successor(prev, 3, ok)
    assert not robot.is_successor(prev, 3, prev)  # nothing happened
    assert not robot.is_successor(prev, 3, np.array([[4, 0, 0, 8], [0] * 4, [0] * 4, [0] * 4]))  # an 8 spawned
    assert not robot.is_successor(prev, 1, ok)  # that was a left move, not right


def test_baxter_env_passes_the_gymnasium_checker():
    import baxter2048.envs  # noqa: F401  (registers the ids)
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    env = gym.make("baxter2048/Baxter2048-v0", max_moves=3)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=1)
    assert obs.shape == env.observation_space.shape and obs.dtype == np.uint8
    assert np.array_equal(info["read_board"], info["true_board"])
    action = int(np.flatnonzero(info["action_mask"])[0])
    obs, reward, terminated, truncated, info = env.step(action)
    assert info["gesture"] == game.ACTIONS[action]
    assert np.array_equal(info["read_board"], info["true_board"]) and reward >= 0
