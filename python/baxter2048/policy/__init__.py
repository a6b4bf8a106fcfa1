"""Policies: a board in, an action out. `make_agent(name)` builds one by name:

- `search`: RandomAgent and Expectimax (no training);
- `agent`: DQNAgent, the trained Q-network (`encoding` is what it reads, `network` the model and files);
- `train` (with `collect`, `replay`, `reward`, `greedy`, `curves`, `checkpoint`; `train_cli`): the
  `train-dqn` command that makes its weights.
"""

from __future__ import annotations

from baxter2048.policy.search import EXPECTIMAX_PRESETS, Expectimax, RandomAgent, expectimax_settings

# The DQN agent (and torch with it) loads only when a "dqn" agent is made: a random or expectimax
# evaluation starts in a quarter of a second instead of two. policy.agent imports nothing of this
# module, so the deferred import is no hidden cycle.
__all__ = ["EXPECTIMAX_PRESETS", "Expectimax", "RandomAgent", "expectimax_settings", "make_agent"]


def make_agent(name: str, seed: int = 0, **kwargs):
    """'random', 'expectimax' (or 'expectimax:deep'), or 'dqn' (the shipped weights; 'dqn:PATH' other
    weights, e.g. a train-dqn output)."""
    base, _, preset = name.partition(":")
    if base == "random":
        return RandomAgent(seed)
    if base == "expectimax":
        return Expectimax(preset or "fast", **kwargs)
    if base == "dqn":
        from baxter2048.policy.agent import DQNAgent

        return DQNAgent.load(preset or kwargs.get("path"))
    raise ValueError(f"unknown agent {name!r}: expected random, expectimax[:fast|:deep] or dqn[:PATH]")
