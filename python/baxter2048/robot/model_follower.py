"""The robot's model playing the knots of a move while the world plays them.

The joint-lag watch compares the arm's encoders after each knot of a move with where the robot's own
model (its nominal world) puts the arm for the same joint targets. Both are MuJoCo worlds stepped with
the GIL released, and the model needs nothing from the world but the targets, which the move knows
before the world plays them: so the model follows each chunk of knots on a thread of its own as soon
as the move hands it to the world, and the watch has its prediction when the move ends instead of
stepping the model afterwards. The numbers are the same (the same steps of the same world, in order).

One worker thread a process serves every follower, in the order the chunks come; a forked child makes
its own (a thread does not survive a fork).
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np

_pool: ThreadPoolExecutor | None = None
_pool_pid = -1
_pool_lock = threading.Lock()


def _worker() -> ThreadPoolExecutor:
    global _pool, _pool_pid
    with _pool_lock:
        if _pool is None or _pool_pid != os.getpid():
            _pool, _pool_pid = ThreadPoolExecutor(max_workers=1, thread_name_prefix="model-follower"), os.getpid()
        return _pool


class ModelFollower:
    """Plays knots of joint targets on `world` (the robot's model, a sim.World) from (q0, qdot0, ctrl0) of
    the arm on the worker thread; `joints()` waits and gives the arm's
    joints after each knot, in the order the chunks came, and puts the world back as it was. Until then
    the world is the follower's: nothing else may step or set it (its single-user check would say so)."""

    def __init__(self, world, q0: np.ndarray, qdot0: np.ndarray, ctrl0: np.ndarray):
        self.world = world
        self._start = (np.array(q0, dtype=np.float64), np.array(qdot0, dtype=np.float64),
                       np.array(ctrl0, dtype=np.float64))
        self._saved: dict | None = None
        self._jobs: list[Future] = []
        self._closed = False

    def add(self, command: np.ndarray, substeps: int = 6) -> None:
        """k x 7 joint targets, the next knots of the move, each held `substeps` steps (queued: the call
        returns at once)."""
        if self._closed:
            raise RuntimeError("ModelFollower.add after joints(): the follower is done")
        self._jobs.append(_worker().submit(self._play, np.array(command, dtype=np.float64), int(substeps)))

    def _play(self, command: np.ndarray, substeps: int) -> np.ndarray:
        world = self.world
        if self._saved is None:
            self._saved = world.get_state()
            state = {k: np.array(v, dtype=np.float64, copy=True) if k != "time" else v
                     for k, v in self._saved.items()}
            q0, qdot0, ctrl0 = self._start
            state["qpos"][:7], state["qvel"][:7], state["ctrl"][:7] = q0, qdot0, ctrl0
            world.set_state(state)
        core = world.core
        out = np.empty((len(command), 7))
        for k, u in enumerate(command):
            core.set_ctrl(u)
            core.step(substeps)
            out[k] = np.asarray(core.get_state()[1], dtype=np.float64)[:7]
        return out

    def _restore(self) -> None:
        if self._saved is not None:
            self.world.set_state(self._saved)

    def joints(self) -> np.ndarray:
        """n x 7: the model's arm after each knot added so far (an exception of the model's comes out
        here); the world is put back as it was whatever happens. Call it once, at the move's end."""
        self._closed = True
        try:
            parts = [job.result() for job in self._jobs]
        finally:
            for job in self._jobs:  # wait for every chunk (a failed one stops none of the others)
                job.exception()
            _worker().submit(self._restore).result()
        return np.vstack(parts) if parts else np.empty((0, 7))

    def close(self) -> None:
        """joints() for a move that failed: waits, puts the world back, and keeps the model's errors."""
        if not self._closed:
            try:
                self.joints()
            except Exception:  # noqa: BLE001 - the move's own error is the one that matters
                pass
