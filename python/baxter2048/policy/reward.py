"""The DQN's reward. The paper: the goal reward "when a tile marked with a goal number comes out", and
the four heuristics (monotonicity, smoothness, free tiles, max value; the C++ functions) as a guide
whose reward is "much lower than the ultimate reward". `cfg` is the trainer's DQNConfig (its goal,
shaping and weight fields)."""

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
