"""Whole games on workers, the one place a backend is chosen: `run_games(factory, seeds, ...)`.

`factory` is a picklable zero-argument callable (a module-level function or a functools.partial of
one) that returns `play(seed) -> dict` (a GameRecord.to_json() dict). It is called once per worker,
which then plays many games with it: the world and the agent are built in the worker, never pickled.

The local backend is a pool of processes that survives its workers: one killed by a signal or the
OOM killer has the games it held played again on a fresh worker, each at most `max_retries` more
times; a seed that never comes back is in the outcome's `missing`. A game that raises (a bug, not a
death) stops the run with that error. Ray: `backend="ray"` (baxter2048.evaluate.ray_backend).

`map_in_order(factory, n, ...)` plays items 0 .. n-1 the same way and yields their results in item
order, at most `window` items ahead of the one the caller waits for (large results, such as rendered
images, never pile up in memory when the caller is slower than the workers).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import threading
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import wait

from baxter2048.evaluate.outcome import RunOutcome, seed_list

BACKENDS = ("local", "ray")
_PARENT_POLL_S = 1.0  # how often an idle worker checks that its parent is still alive


class GameError(RuntimeError):
    """A game raised in its worker (the worker's traceback is in the message)."""


def local_cpus() -> int:
    """The CPUs this process may run on (its affinity, where the system says; else the machine's)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def check_workers(workers: int, backend: str = "local", what: str = "--workers") -> int:
    """`workers` as the run will use it: below 1 is an error; above this machine's CPUs (local) a
    warning, and the CPUs' count is used. Ray's cluster caps its own (its backend knows the CPUs)."""
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise TypeError(f"{what} must be a whole number, got {workers!r}")
    if workers < 1:
        raise ValueError(f"{what} must be at least 1, got {workers}")
    cpus = local_cpus()
    if backend == "local" and workers > cpus:
        print(f"warning: {what} {workers} is more than this machine's {cpus} CPUs; using {cpus}", file=sys.stderr)
        return cpus
    return workers


def check_backend(backend: str) -> None:
    """A backend's name (ValueError naming the allowed ones); Ray's needs Ray installed (RuntimeError)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}: the backends are {', '.join(BACKENDS)}")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError as exc:
            raise RuntimeError("--backend ray needs Ray: pip install 'baxter2048[ray]'") from exc


def run_games(factory: Callable[[], Callable[[int], dict]], seeds: Iterable[int], *, workers: int,
              on_result: Callable[[int, dict], None] | None = None, backend: str = "local",
              address: str | None = None, max_retries: int = 2, chunk: int = 1,
              progress: Callable[[int], None] | None = None, start_method: str = "fork",
              inline: bool = False, window: Window | None = None) -> RunOutcome:
    """Plays every seed once on `workers` workers and returns what came back. `on_result(seed, record)`
    and `progress(n_done)` are called here, in completion order, as each game ends. `chunk` seeds
    travel together (fast engine games). `window`: a chunk is handed out only when the window admits
    its first seed (map_in_order). `inline=True` (games that take this process little): a local
    one-worker run is played in this process; on Ray this process plays the games until Ray's runtime
    and its first actor have started (ray_backend.run_games_ray). Local only: `start_method` of the
    worker processes ("fork", or "spawn" where the parent holds threads or a renderer)."""
    check_backend(backend)
    if max_retries < 0:
        raise ValueError(f"max_retries must be 0 or more, got {max_retries}")
    if chunk < 1:
        raise ValueError(f"chunk must be at least 1, got {chunk}")
    seeds = list(seeds)
    if len(set(seeds)) != len(seeds):
        raise ValueError("run_games: a seed is given more than once")
    if backend == "ray":
        from baxter2048.evaluate.ray_backend import RayGameError, run_games_ray

        try:
            return run_games_ray(factory, seeds, workers=check_workers(workers, "ray"), on_result=on_result,
                                 address=address, max_retries=max_retries, chunk=chunk, progress=progress,
                                 window=window, inline=inline)
        except RayGameError as exc:
            raise GameError(str(exc)) from exc
    workers = check_workers(workers)
    if not seeds:
        return RunOutcome({}, [], 0)
    if inline and workers == 1 and window is None:
        return _run_inline(factory, seeds, on_result, progress)
    return _LocalPool(factory, seeds, min(workers, -(-len(seeds) // chunk)), on_result, max_retries, chunk,
                      progress, start_method, window).run()


class Window:
    """Which seeds a run may hand out now: those below `consumed + size`, where `consumed` is what the
    caller has taken so far (map_in_order's items are their seeds). `advance` wakes a local pool's
    loop through a pipe; `cancel` ends the run (the caller stopped listening)."""

    def __init__(self, size: int):
        if size < 1:
            raise ValueError(f"window must be at least 1, got {size}")
        self.size, self.consumed, self.cancelled = size, 0, False
        self._read, self._write = os.pipe()

    def admits(self, seed: int) -> bool:
        return not self.cancelled and seed < self.consumed + self.size

    def advance(self, consumed: int) -> None:
        self.consumed = consumed
        self._wake()

    def cancel(self) -> None:
        self.cancelled = True
        self._wake()

    def raise_if_cancelled(self) -> None:
        if self.cancelled:
            raise Cancelled

    def _wake(self) -> None:
        try:
            os.write(self._write, b"x")
        except OSError:  # closed, or the pipe is full of wake-ups already
            pass

    def fileno(self) -> int:
        return self._read

    def drain(self) -> None:
        os.set_blocking(self._read, False)
        try:
            while os.read(self._read, 4096):
                pass
        except (BlockingIOError, OSError):
            pass

    def close(self) -> None:
        for fd in (self._read, self._write):
            try:
                os.close(fd)
            except OSError:
                pass


class Cancelled(Exception):
    """The caller of map_in_order stopped taking results: the run ends, its workers stopped."""


def map_in_order(factory: Callable[[], Callable[[int], object]], n: int, *, workers: int, backend: str = "local",
                 address: str | None = None, window: int | None = None, chunk: int = 1,
                 max_retries: int = 2, start_method: str = "spawn") -> Iterator:
    """`play(i)` for i in 0 .. n-1, yielded in order of i, played by `workers` workers built with
    `factory` (as run_games does; one local worker: here, in this process, one after another). At
    most `window` items (default 4 chunks a worker) are handed out past the one being waited for.
    An item that never comes back (its workers died max_retries + 1 times) is a GameError here."""
    check_backend(backend)
    workers = check_workers(workers, backend)
    if backend == "local" and workers == 1:
        play = factory()
        for i in range(n):
            yield play(i)
        return
    if backend == "ray":
        from baxter2048.evaluate.ray_backend import connect

        connect(address)  # here, not in the run's thread: Ray's own start wants the main thread
    gate = Window(window or 4 * chunk * workers)
    results: dict[int, object] = {}
    done = threading.Condition()
    ended: list = []  # the run's RunOutcome, or the exception it raised

    def keep(i: int, value) -> None:
        with done:
            results[i] = value
            done.notify()

    def play_all() -> None:
        try:
            out = run_games(factory, range(n), workers=workers, on_result=keep, backend=backend, address=address,
                            max_retries=max_retries, chunk=chunk, window=gate,
                            **({"start_method": start_method} if backend == "local" else {}))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            out = exc
        with done:
            ended.append(out)
            done.notify()

    thread = threading.Thread(target=play_all, name="map_in_order", daemon=True)
    thread.start()
    try:
        for i in range(n):
            with done:
                while i not in results and not ended:
                    done.wait()
                if i not in results:
                    out = ended[0]
                    if isinstance(out, BaseException) and not isinstance(out, Cancelled):
                        raise out
                    raise GameError(f"item {i} never came back from its workers (missing: {seed_list(out.missing)})")
                value = results.pop(i)
            gate.advance(i + 1)
            yield value
    finally:
        gate.cancel()
        thread.join()
        gate.close()


def _run_inline(factory, seeds, on_result, progress) -> RunOutcome:
    play = factory()
    results: dict[int, dict] = {}
    for s in seeds:
        results[s] = record = play(s)
        if on_result is not None:
            on_result(s, record)
        if progress is not None:
            progress(len(results))
    return RunOutcome(results, [], 0)


# --- the worker ---------------------------------------------------------------------------------
def _worker_main(factory, conn) -> None:
    """Plays the chunks of seeds the parent sends (None: stop); sends back ("ok", [(seed, record), ...])
    or ("error", seed, exception, traceback text). Exits on its own when the parent is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle; it stops the workers
    parent = os.getppid()
    try:
        play = factory()
    except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent, named
        _send_error(conn, None, exc)
        return
    while True:
        while not conn.poll(_PARENT_POLL_S):
            if os.getppid() != parent:
                return
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        out = []
        for s in task:
            try:
                out.append((s, play(s)))
            except BaseException as exc:  # noqa: BLE001
                _send_error(conn, s, exc)
                return
        conn.send(("ok", out))


def _send_error(conn, seed, exc: BaseException) -> None:
    text = traceback.format_exc()
    try:
        conn.send(("error", seed, exc, text))
    except Exception:  # an exception that does not pickle: its text goes instead
        conn.send(("error", seed, GameError(f"{type(exc).__name__}: {exc}"), text))


# --- the pool -----------------------------------------------------------------------------------
class _Worker:
    def __init__(self, ctx, factory):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_worker_main, args=(factory, child), daemon=True)
        self.process.start()
        child.close()
        self.task: list[int] | None = None

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except (OSError, ValueError):
            pass

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(timeout=5)
        self.conn.close()


class _LocalPool:
    def __init__(self, factory, seeds, workers, on_result, max_retries, chunk, progress, start_method, window=None):
        methods = mp.get_all_start_methods()
        self.ctx = mp.get_context(start_method if start_method in methods else "spawn")
        self.factory, self.n_workers = factory, workers
        self.on_result, self.progress, self.max_retries = on_result, progress, max_retries
        self.queue = deque(seeds[i : i + chunk] for i in range(0, len(seeds), chunk))
        self.attempts = dict.fromkeys(seeds, 0)
        self.outcome = RunOutcome({}, [], 0)
        self.workers: list[_Worker] = []
        self.window = window
        self.waiting: list[_Worker] = []  # workers the window holds back, idle

    def run(self) -> RunOutcome:
        try:
            for _ in range(self.n_workers):
                self._start_worker()
            while self.workers:
                extra = [] if self.window is None else [self.window]
                ready = wait([w.conn for w in self.workers] + [w.process.sentinel for w in self.workers] + extra)
                if self.window is not None and self.window in ready:
                    self.window.drain()
                    self.window.raise_if_cancelled()
                    waiting, self.waiting = self.waiting, []
                    for w in waiting:
                        self._give_task(w)
                for w in list(self.workers):
                    if w.conn in ready or w.process.sentinel in ready:
                        self._serve(w)
            self.outcome.missing.sort()
            return self.outcome
        finally:
            for w in self.workers:
                w.kill()
            self.workers = []

    def _start_worker(self) -> None:
        w = _Worker(self.ctx, self.factory)
        self.workers.append(w)
        self._give_task(w)

    def _give_task(self, w: _Worker) -> None:
        if self.queue and self.window is not None and not self.window.admits(self.queue[0][0]):
            w.task = []  # held back by the window: no seed of its own, woken when the window moves
            self.waiting.append(w)
        elif self.queue:
            w.task = self.queue.popleft()
            try:
                w.conn.send(w.task)
            except (OSError, ValueError):  # it died meanwhile: the task was never its; the death is seen next
                self.queue.appendleft(w.task)
                w.task = []
        else:
            w.task = None
            w.stop()

    def _serve(self, w: _Worker) -> None:
        """Reads what `w` sent; a worker whose pipe closed or whose process ended is dead (or done)."""
        closed = False
        while True:
            try:
                if not w.conn.poll():
                    break
                msg = w.conn.recv()
            except (EOFError, OSError):
                closed = True
                break
            if msg[0] == "error":
                _, seed, exc, text = msg
                where = "while starting a worker" if seed is None else f"in game seed {seed}"
                raise GameError(f"a game raised {where}: {type(exc).__name__}: {exc}\n{text}") from exc
            for s, record in msg[1]:
                self._accept(s, record)
            self._give_task(w)
        if not closed and w.process.is_alive():
            return  # all read, and it plays on
        w.process.join(timeout=5)
        self.workers.remove(w)
        if w in self.waiting:
            self.waiting.remove(w)
        w.kill()
        if w.task is None:
            return  # it stopped when told to
        self.outcome.lost_workers += 1
        again = [s for s in w.task if self.attempts[s] < self.max_retries]
        given_up = [s for s in w.task if self.attempts[s] >= self.max_retries]
        what = f"playing seeds {seed_list(w.task)}" if w.task else "between games"
        print(f"warning: a worker (pid {w.process.pid}) died ({_death(w.process.exitcode)}) {what}"
              + (f"; played again: {seed_list(again)}" if again else "")
              + (f"; given up after {self.max_retries} retries: {seed_list(given_up)}" if given_up else ""),
              file=sys.stderr)
        for s in w.task:
            self.attempts[s] += 1
        self.outcome.missing += given_up
        self.queue.extendleft([s] for s in reversed(again))  # one at a time now: a seed that kills its
        # worker takes no other with it
        if self.queue and len(self.workers) < self.n_workers:
            self._start_worker()

    def _accept(self, seed: int, record: dict) -> None:
        if seed in self.attempts:
            self.outcome.take(seed, record, self.on_result, self.progress)


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"signal {-exitcode}"
    return f"exit status {exitcode}"

