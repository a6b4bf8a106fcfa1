"""The trainer's resumable checkpoint (checkpoint.pt beside its weights): everything a resumed run needs to
go on bit for bit - the networks, the optimizer, the replay memory, the generator, the counters, the log,
and the games in play (rebuilt from their seeds and moves: the engine is deterministic under its seed).
It loads with torch.load(..., weights_only=True) and is checked (every part there, both networks' weights of
the architecture's shapes and finite) before anything is restored; its "online" is a QNetwork's state_dict whichever
loop wrote it, so network.network_from_file reads it. `trainer` is a train.Trainer (which checks that a
checkpoint's config fits the run before restore)."""

from __future__ import annotations

import dataclasses
import json
import sys
from collections import deque
from pathlib import Path

import numpy as np
import torch

from baxter2048 import game
from baxter2048.policy.network import (
    CHECKPOINT_FORMAT,
    WEIGHTS_FORMAT,
    OneHotQNetwork,
    check_weights,
    network_of,
)


def _weights(trainer, net) -> dict:
    """A network's weights as a QNetwork's state_dict (the batch loop holds them as a OneHotQNetwork)."""
    if isinstance(net, OneHotQNetwork):
        return {k: v.clone() for k, v in net.copy_to(trainer.evaluated).state_dict().items()}
    return net.state_dict()


def _load_weights(trainer, net, weights: dict) -> None:
    if isinstance(net, OneHotQNetwork):
        trainer.evaluated.load_state_dict(weights)
        net.load_network(trainer.evaluated)
    else:
        net.load_state_dict(weights)


def save(trainer, path: Path) -> None:
    state = {
        "format": CHECKPOINT_FORMAT,
        "version": 1,
        "config": dataclasses.asdict(trainer.cfg),
        "architecture": trainer.online.architecture(),
        "online": _weights(trainer, trainer.online),
        "target": _weights(trainer, trainer.target_net),
        "optimizer": trainer.optimizer.state_dict(),
        "memory": trainer.memory.state_dict(),
        "rng": trainer.rng.bit_generator.state,
        "step": trainer.step,
        "learning_iterations": trainer.learning_iterations,
        "log": json.dumps(trainer.log),
        "best_rate": trainer.best_rate,
        "wall_s": trainer.wall_s,
        "cpu_s": trainer.cpu_s,
    }
    if trainer.collector is not None:
        state["collector"] = trainer.collector.state_dict()
    else:  # the single loop's one game
        state.update({
            "episode": trainer.episode,
            "episode_actions": list(trainer.episode_actions),
            "in_episode": trainer.game is not None,
            "history_boards": torch.from_numpy(trainer.history.states[0].view(np.int64).copy()),
            "history_actions": torch.from_numpy(trainer.history.actions[0].copy()),
            "pending": [
                (torch.from_numpy(b.view(np.int64).copy()), torch.from_numpy(a.copy()), int(act), float(r))
                for b, a, act, r in trainer.pending
            ],
        })
    tmp = path.with_name(path.name + ".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


# what restore reads (cpu_s and the loop's own parts are checked where they are used)
_REQUIRED = ("config", "architecture", "online", "target", "optimizer", "memory", "rng", "step",
             "learning_iterations", "log", "best_rate", "wall_s")


def read(path: Path) -> dict:
    """A training checkpoint, checked before anything is restored from it: that it is one, that it has
    every part, and that both networks' weights have the shapes of its architecture and are finite.
    FileNotFoundError or ValueError naming the file and what is wrong (loaded with weights_only=True)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"training checkpoint not found: {path}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types; its text is not ours to show (it suggests unsafe loads)
        raise ValueError(f"cannot read training checkpoint {path}: the file is damaged or not a baxter2048 "
                         f"checkpoint ({type(exc).__name__})") from None
    if not isinstance(state, dict) or state.get("format") not in (WEIGHTS_FORMAT, CHECKPOINT_FORMAT):
        raise ValueError(f"{path} is not a baxter2048 training checkpoint")
    if state["format"] != CHECKPOINT_FORMAT:
        raise ValueError(f"{path} holds weights only, not a resumable training checkpoint")
    missing = [k for k in _REQUIRED if k not in state]
    if missing:
        raise ValueError(f"training checkpoint {path} lacks {', '.join(missing)} (damaged, or not written by "
                         "train-dqn)")
    net = network_of(f"training checkpoint {path}", state["architecture"])
    for part in ("online", "target"):
        check_weights(path, f"its {part} network", state[part], net)
    return state


def restore(trainer, state: dict, path: Path) -> None:
    _load_weights(trainer, trainer.online, state["online"])
    _load_weights(trainer, trainer.target_net, state["target"])
    trainer.optimizer.load_state_dict(state["optimizer"])
    trainer.memory.load_state_dict(state["memory"])
    trainer.rng.bit_generator.state = state["rng"]
    trainer.step, trainer.learning_iterations = int(state["step"]), int(state["learning_iterations"])
    trainer.log, trainer.best_rate = json.loads(state["log"]), float(state["best_rate"])
    trainer.wall_s, trainer.cpu_s = float(state["wall_s"]), float(state.get("cpu_s", 0.0))
    if trainer.collector is not None:
        trainer.collector.load_state_dict(state["collector"], str(path))
        return
    trainer.episode = int(state["episode"])
    trainer.history.states[0] = state["history_boards"].numpy().view(np.uint64)
    trainer.history.actions[0] = state["history_actions"].numpy()
    trainer.pending = deque(
        (b.numpy().view(np.uint64).copy(), a.numpy().copy(), act, r) for b, a, act, r in state["pending"]
    )
    trainer.game = None
    if state["in_episode"]:  # replay the episode's moves: the engine is deterministic under its seed
        trainer.game = game.Game(trainer.episode_seed(trainer.episode))
        for a in state["episode_actions"]:
            trainer.game.step(a)
        trainer.episode_actions = list(state["episode_actions"])
        if trainer.game.bits != int(trainer.history.states[0, 0]):
            # Only when the engine's spawn sequence changed since the checkpoint was written (a new
            # build): the interrupted episode cannot be rebuilt, so it is dropped and the next begins.
            print(
                f"warning: {path}: replaying the interrupted episode did not give the saved board "
                "(the game engine changed?); it is dropped and training goes on with a new episode",
                file=sys.stderr,
            )
            trainer.game, trainer.episode_actions = None, []
            trainer.pending.clear()
