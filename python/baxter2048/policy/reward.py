"""The DQN's reward. The paper: the goal reward "when a tile marked with a goal number comes out", and
the four heuristics (monotonicity, smoothness, free tiles, max value; the C++ functions) as a guide
whose reward is "much lower than the ultimate reward". `cfg` is the trainer's DQNConfig (its goal,
shaping and weight fields). `step_rewards` is the same for many steps at once (the batch loop).
"""

from __future__ import annotations

import math

import numpy as np

from baxter2048 import game


def heuristic_value(bits: int, cfg) -> float:
    """phi(s): the weighted heuristics of a board (game.evaluate's formula with the config's weights)."""
    mono, smooth, free, max_exp = game.heuristics_bits(np.array([bits], np.uint64))[0]
    return (
        cfg.w_monotonicity * mono
        + cfg.w_smoothness * smooth
        + cfg.w_free_tiles * math.log(free + 1.0)
        + cfg.w_max_value * max_exp
    )


def step_reward(
    cfg,
    bits_before: int,
    bits_after: int,
    gain: int,
    reached_goal: bool,
    lost: bool,
    terminal: bool,
) -> float:
    """The goal reward, plus the shaping: 'state' (scale x phi(s'), the paper's), 'potential'
    (scale x (gamma phi(s') - phi(s)), with phi = 0 at the end), or 'none'; plus the score reward and
    minus the loss penalty where the config asks for them."""
    r = cfg.goal_reward if reached_goal else 0.0
    if cfg.shaping == "state":
        r += cfg.shaping_scale * heuristic_value(bits_after, cfg)
    elif cfg.shaping == "potential":
        phi_after = 0.0 if terminal else heuristic_value(bits_after, cfg)
        r += cfg.shaping_scale * (cfg.gamma * phi_after - heuristic_value(bits_before, cfg))
    r += cfg.score_reward * gain / cfg.target
    if lost:
        r -= cfg.loss_penalty
    return r


def heuristic_values(features: np.ndarray, cfg) -> np.ndarray:
    """phi of many boards from their heuristics, float[N, 4] (monotonicity, smoothness, free tiles, max
    exponent: game.heuristics_bits' or TransitionBatch's columns)."""
    mono, smooth, free, max_exp = np.asarray(features, np.float64).T
    return (
        cfg.w_monotonicity * mono
        + cfg.w_smoothness * smooth
        + cfg.w_free_tiles * np.log(free + 1.0)
        + cfg.w_max_value * max_exp
    )


def step_rewards(
    cfg,
    features_before: np.ndarray,
    features_after: np.ndarray,
    gain: np.ndarray,
    reached_goal: np.ndarray,
    lost: np.ndarray,
    terminal: np.ndarray,
) -> np.ndarray:
    """step_reward for many steps at once, each from the heuristics of its boards before and after."""
    r = np.where(reached_goal, cfg.goal_reward, 0.0)
    if cfg.shaping == "state":
        r = r + cfg.shaping_scale * heuristic_values(features_after, cfg)
    elif cfg.shaping == "potential":
        phi_after = np.where(terminal, 0.0, heuristic_values(features_after, cfg))
        r = r + cfg.shaping_scale * (cfg.gamma * phi_after - heuristic_values(features_before, cfg))
    r = r + cfg.score_reward * np.asarray(gain, np.float64) / cfg.target
    return r - np.where(lost, cfg.loss_penalty, 0.0)
