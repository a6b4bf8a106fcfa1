"""Whole games on Ray actors: `run_games_ray(factory, seeds, ...)`, the executor's `backend="ray"`.

Each actor calls `factory()` once a run (the world and the agent are built inside it; pybind11
objects are never pickled) and then plays chunk after chunk of seeds. An actor holds one chunk at a
time and gets the next as soon as it hands one back, so results stream back in completion order. An
actor whose run has no more chunks is kept idle for the process's next run (its process started,
Python's and torch's imports done: the robot's games of an evaluation start on the actors that
played its engine's games). A game that raises stops the run with that error. An actor that dies
(a signal, the OOM killer, a lost node) has its chunk played again on a fresh actor, each seed at most
`max_retries` more times; a seed reported once is never reported again.

`address=None` starts a Ray runtime on this machine alone, on the loopback address; `"auto"` joins the
cluster `ray start` made here (or RAY_ADDRESS), `"HOST:PORT"` the one at that address; either is kept
for the process's later runs. An address where nothing answers fails within seconds, naming it.

A runtime of its own is a light one: the GCS and a raylet (with the two agents the raylet cannot do
without), no dashboard API server, no autoscaler monitor, no log monitor, no metrics, no workers
started before an actor asks for one; its CPUs this machine's. Started by connect_early with the
games' modules, its workers are forked from a process that has imported Ray and those modules
while the raylet waited for its agents (ray_zygote), not each a fresh Python importing them all.
It stops when the process exits, before Ray's own exit handler (which sleeps half a second first
and gives the GCS a second to end that it does not take): stop_own_runtime.
"""

from __future__ import annotations

import atexit
import gc
import importlib
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable

from baxter2048.evaluate.outcome import RunOutcome, seed_list

# Ray reads these when it starts; set before any `import ray` in this process and its children.
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

LOOPBACK = "127.0.0.1"
OBJECT_STORE_BYTES = 200 * 1024**2  # a local runtime's object store: records are small
CONNECT_TIMEOUT_S = 3.0             # how long an --address may take to answer at all
STALL_S = 300.0                     # no actor started or finished anything for this long: give up
INSTALL_HINT = "--backend ray needs Ray: pip install 'baxter2048[ray]'"
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
# A runtime of its own: no metrics (the agents and every worker would export them every few seconds),
# no idle workers started when the driver joins (the actors start their own).
LIGHT_CONFIG = {"enable_metrics_collection": False, "prestart_worker_first_driver": False}
STOP_WAIT_S = 5.0                   # how long the raylet may take to end its workers and itself


class RayConnectError(ConnectionError, ValueError, RuntimeError):
    """No Ray cluster at the address given, or it would not let this process join: a bad --address,
    which the commands report as they report a bad option (hence ValueError and RuntimeError too)."""


class GameActor:
    """One Ray worker process: a run's player (`start(factory)` builds it here), reused for every
    chunk of seeds it is given; kept idle after its run for this process's next one (the engine's
    games and then the robot's of one evaluation), which starts it with its own factory."""

    def __init__(self):
        self._play = None
        for name in THREAD_VARIABLES:  # one worker, one core: before torch or OpenCV is imported here
            os.environ.setdefault(name, "1")

    def warm(self, modules: tuple[str, ...]) -> int:
        """Imports `modules` (torch, the robot's: what a first game would wait for), ahead of any run,
        torch's pool kept to one thread (the C++ core keeps OpenCV's to one)."""
        for name in modules:
            importlib.import_module(name)
        if "torch" in sys.modules:
            sys.modules["torch"].set_num_threads(1)
        return os.getpid()

    def start(self, factory: Callable[[], Callable[[int], dict]]) -> int:
        self._play = None  # the last run's player goes before the next is built
        gc.collect()
        self._play = factory()
        return os.getpid()

    def play(self, seeds: list[int]) -> list[tuple[int, dict]]:
        return [(s, self._play(s)) for s in seeds]


class RayGameError(RuntimeError):
    """A game (or a player's start) raised in a Ray actor: the actor's traceback is in the message."""


_IDLE: dict = {"job": None, "actors": []}  # this process's idle actors, for the Ray job that made them


def idle_actors(ray) -> list:
    """The actors earlier runs of this process left idle (none after Ray was started again: a job
    is its cluster's session and its number there)."""
    context = ray.get_runtime_context()
    job = (context.get_session_name(), context.get_job_id())
    if _IDLE["job"] != job:
        _IDLE.update(job=job, actors=[])
    return _IDLE["actors"]


def import_ray():
    try:
        import ray
    except ImportError as exc:
        raise RuntimeError(INSTALL_HINT) from exc
    return ray


def keep_loopback() -> None:
    """Ray turns a loopback node address into this machine's network address (for other machines to
    reach) and then listens on every interface; here a loopback address stays loopback, so a runtime
    or a test cluster on this machine alone is reachable from it alone."""
    from ray._private import services

    original = services.resolve_ip_for_localhost
    if getattr(original, "keeps_loopback", False):
        return

    def resolve(host: str) -> str:
        return host if _is_loopback(host) else original(host)

    resolve.keeps_loopback = True
    services.resolve_ip_for_localhost = resolve


def _is_loopback(host: str) -> bool:
    return host == "localhost" or host.startswith("127.") or host == "::1"


def resolve_address(address: str) -> str:
    """`auto` as Ray finds it (RAY_ADDRESS, else the cluster `ray start` last made on this machine),
    or HOST:PORT as given; ValueError when there is none or it is not HOST:PORT."""
    if address == "auto":
        found = os.environ.get("RAY_ADDRESS")
        if not found:
            current = os.path.join(os.environ.get("RAY_TMPDIR", "/tmp"), "ray", "ray_current_cluster")
            if os.path.exists(current):
                with open(current) as f:
                    found = f.read().strip()
        if not found:
            raise ValueError("--address auto: no Ray cluster on this machine (start one with `ray start --head`, "
                             "or give HOST:PORT)")
        address = found
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"--address {address!r}: expected HOST:PORT (or auto)")
    return address


def check_reachable(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """A TCP connection to HOST:PORT within timeout_s, else RayConnectError naming the address (Ray's
    own connect retries for minutes)."""
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise RayConnectError(f"--address {address}: no Ray cluster answers there ({exc})") from None


_NONE = object()
_JOINED: object = _NONE  # the address connect() initialised Ray with (None: a runtime of its own)


_EARLY: dict = {}  # address -> connect_early's [thread, what it raised or None, done]


class _NotMainThreadNotice(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return "not the main thread" not in record.getMessage()


def connect_early(address: str | None, workers: int, modules: tuple[str, ...] = ()) -> None:
    """connect(address) in a thread of its own, and then up to `workers` actors that import
    `modules`, kept idle for the first run: Ray's processes and the actors start while this process
    goes on with its own start (its imports, the agent, the records); the first connect(address)
    waits for them, and raises what the thread raised (a bad address, named). Ray's runtime started
    outside the main thread sets no SIGTERM handler: connect sets Ray's (exit, so that Ray shuts
    down) when it joins. The thread never ends: Ray starts its processes (GCS, raylet) with
    PR_SET_PDEATHSIG, which kills them when the thread that started them ends, not the process."""
    if address in _EARLY or (import_ray().is_initialized() and _JOINED == address):
        return
    entry: list = [None, None, threading.Event()]  # the thread, what it raised, set when it is done

    def start() -> None:
        try:
            ray = connect(address, _early=True, preload=tuple(modules))
            idle = idle_actors(ray)
            actor_class = ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(GameActor)
            for _ in range(max(0, min(workers, cluster_cpus(ray)) - len(idle))):
                actor = actor_class.remote()
                actor.warm.remote(tuple(modules))  # its start(factory) of the first run queues behind it
                idle.append(actor)
        except BaseException as exc:  # noqa: BLE001 - raised again by connect() in the caller's thread
            entry[1] = exc
        entry[2].set()
        threading.Event().wait()  # Ray's processes live as long as this thread (see above)

    entry[0] = threading.Thread(target=start, name="ray-connect", daemon=True)
    _EARLY[address] = entry
    entry[0].start()


def _join_early(address: str | None) -> None:
    entry = _EARLY.pop(address, None)
    if entry is None:
        return
    entry[2].wait()
    if entry[1] is not None:
        raise entry[1]
    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
        signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(signum))


def settle_early(address: str | None) -> None:
    """Waits for a connect_early(address) that no run joined (its command failed first, a bad agent
    say), so that Ray's exit does not meet its start halfway; what it raised is dropped: the command
    reports its own error."""
    entry = _EARLY.pop(address, None)
    if entry is not None:
        entry[2].wait()


_OWN: dict = {}  # the runtime this process started: {"node": Ray's Node of its GCS and raylet}


def _start_own_runtime(ray, cpus: int, preload: tuple[str, ...] = ()) -> None:
    """A light runtime on the loopback address (see the module's docstring), joined as its driver;
    token authentication as ray.init's own runtime has it. `preload`: its workers are forked from a
    process that has imported Ray and these modules (ray_zygote)."""
    from ray._private import node, parameter
    from ray._private.authentication import authentication_token_setup as auth

    class LightNode(node.Node):
        def start_api_server(self, *, include_dashboard, raise_on_failure):  # the dashboard's and the
            return None  # job API's server: neither is used by a runtime that lives for one command

        def start_raylet(self, *args, **kwargs):
            super().start_raylet(*args, **kwargs)
            if listening:  # the workers' template, while the raylet waits for its agents
                from baxter2048.evaluate import ray_zygote

                raylet = self.all_processes["raylet"][0].process.pid
                _OWN["template"] = ray_zygote.start_template(listening.pop(), preload, {
                    "RAY_RAYLET_PID": str(raylet), "RAY_JOB_ID": ray.JobID.from_int(1).hex(),  # the driver's
                    "RAY_LD_PRELOAD_ON_WORKERS": os.environ.get("RAY_LD_PRELOAD_ON_WORKERS", "0")})  # as Ray's

    auth.enable_token_auth_by_default()
    auth.ensure_token_if_auth_enabled({}, create_token_if_missing=True)
    template, listening = {}, []
    if preload:
        from baxter2048.evaluate import ray_zygote

        server, address = ray_zygote.listen()
        listening.append(server)
        _OWN["template_folder"] = os.path.dirname(address)
        template = {"worker_path": ray_zygote.__file__, "env_vars": {ray_zygote.ADDRESS_VARIABLE: address}}
    params = parameter.RayParams(node_ip_address=LOOPBACK, num_cpus=cpus, object_store_memory=OBJECT_STORE_BYTES,
                                 include_dashboard=False, include_log_monitor=False, no_monitor=True,
                                 _system_config=dict(LIGHT_CONFIG), **template)
    own = LightNode(params, head=True, shutdown_at_exit=False, spawn_reaper=True)
    _OWN["node"] = own
    atexit.register(stop_own_runtime)  # after Ray's import: run before Ray's own exit handler
    ray.init(address=own.address, _node_ip_address=LOOPBACK, log_to_driver=False, logging_level=logging.WARNING,
             configure_logging=False)


def stop_own_runtime() -> None:
    """Ends the runtime this process started, if any, and every process of it: the driver leaves
    (its actors end with it); the raylet, sent SIGTERM, ends its workers and agents and leaves the
    GCS (in ~0.05 s; killed, with what it started, after STOP_WAIT_S); then the GCS is killed - told
    to end, it waits on for a minute and more, where Ray's own exit gives it a second and kills it."""
    global _JOINED
    own = _OWN.pop("node", None)
    if own is None:
        _stop_template()
        return
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized() and _JOINED is None:
        ray.shutdown()
        _JOINED = _NONE
    processes = {kind: [info.process for info in infos] for kind, infos in own.all_processes.items()}
    for kind in sorted(processes, key=lambda k: k != "raylet"):  # the raylet first, the GCS after it
        for p in processes[kind]:
            if p.poll() is not None:
                continue
            if kind != "raylet":
                p.kill()
                p.wait()
                continue
            children = _children(p.pid)
            p.terminate()
            try:
                p.wait(timeout=STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
                for pid in children:  # its agents and workers, which outlive a raylet killed
                    _kill_quietly(pid)
    own.all_processes.clear()
    _stop_template()


def _stop_template() -> None:
    """The process the workers were forked from (its children, the workers, end with it)."""
    template = _OWN.pop("template", None)
    if template is not None and template.poll() is None:
        template.kill()
        template.wait()
    folder = _OWN.pop("template_folder", None)
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)


def _children(pid: int) -> list[int]:
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(x) for x in f.read().split()]
    except OSError:
        return []


def _kill_quietly(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass


def connect(address: str | None, _early: bool = False, preload: tuple[str, ...] = ()):
    """Ray, initialised: a runtime of its own on the loopback address (address None) or joined to the
    cluster at `address`. What this makes is kept for the rest of the process (the engine's and the
    robot's games of one evaluation share it; Ray shuts it down at exit); Ray initialised by someone
    else (a Tune trial, a test) is used as it is. One begun by connect_early is waited for."""
    global _JOINED
    if not _early:
        _join_early(address)
    ray = import_ray()
    if ray.is_initialized():
        if _JOINED is _NONE or _JOINED == address:
            return ray  # someone else's, or ours for this address
        ray.shutdown()  # ours, for another address
    _JOINED = _NONE
    stop_own_runtime()  # one left by a ray.shutdown() elsewhere (a test's), or the one just left
    quiet = logging.getLogger("ray._private.authentication.authentication_token_setup")
    level = quiet.level
    quiet.setLevel(logging.ERROR)  # Ray's notice that it made a token for its own runtime
    notice = _NotMainThreadNotice()
    logging.getLogger("ray._private.worker").addFilter(notice)  # connect_early's: its SIGTERM handler is set later
    try:
        if address is None:
            keep_loopback()
            _start_own_runtime(ray, os.cpu_count() or 1, preload)
        else:
            resolved = resolve_address(address)
            check_reachable(resolved)
            loopback = _is_loopback(resolved.rpartition(":")[0])
            if loopback:
                keep_loopback()
            try:
                ray.init(address=resolved, log_to_driver=False, logging_level=logging.WARNING,
                         configure_logging=False, **({"_node_ip_address": LOOPBACK} if loopback else {}))
            except Exception as exc:
                raise RayConnectError(f"--address {address}: cannot join the Ray cluster at {resolved}: {exc} "
                                      "(a cluster with token authentication wants RAY_AUTH_MODE=token and its "
                                      "token here)") from exc
    finally:
        quiet.setLevel(level)
        logging.getLogger("ray._private.worker").removeFilter(notice)
    _JOINED = address
    return ray


def cluster_cpus(ray) -> int:
    return int(ray.cluster_resources().get("CPU", 0))


def run_games_ray(factory: Callable[[], Callable[[int], dict]], seeds: Iterable[int], *, workers: int,
                  on_result: Callable[[int, dict], None] | None = None, address: str | None = None,
                  max_retries: int = 2, chunk: int = 1, progress: Callable[[int], None] | None = None,
                  window=None, inline: bool = False) -> RunOutcome:
    """Plays every seed once on `workers` Ray actors of one CPU each; see the module's docstring.
    `window` (executor.Window): a chunk is handed out only when it admits the chunk's first seed.
    `inline=True` (games that take this process little, the engine's): until Ray's runtime (one of
    its own, started by connect_early) and the first actor have started, this process plays the
    chunks itself, one after another."""
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    seeds = list(seeds)
    if not seeds:
        return RunOutcome({}, [], 0)
    here = _Here(factory, on_result, progress) if inline and window is None else None
    early = _EARLY.get(address) if address is None else None  # a cluster's address: checked first
    if here is not None and early is not None:
        while seeds and not early[2].is_set():  # the runtime is starting in connect_early's thread
            task, seeds = seeds[:chunk], seeds[chunk:]
            here.play(task)
        if not seeds:
            return here.outcome
    ray = connect(address)
    cpus = cluster_cpus(ray)
    if workers > cpus:
        where = "this machine's Ray runtime" if address is None else f"the Ray cluster at {address}"
        print(f"warning: --workers {workers} is more than the {cpus} CPUs of {where}; using {cpus}", file=sys.stderr)
        workers = max(cpus, 1)
    workers = min(workers, -(-len(seeds) // chunk))
    return _RayRun(ray, factory, seeds, workers, on_result, max_retries, chunk, progress, window, here).run()


class _Here:
    """The games this process plays itself (run_games_ray's inline), their records passed on as the
    actors' are."""

    def __init__(self, factory, on_result, progress):
        self.factory, self._play = factory, None
        self.on_result, self.progress = on_result, progress
        self.outcome = RunOutcome({}, [], 0)

    def play(self, task: list[int]) -> None:
        if self._play is None:
            self._play = self.factory()
        for s in task:
            try:
                record = self._play(s)
            except Exception as exc:  # a bug in the game, as an actor's would be reported
                raise RayGameError(f"a game raised in game seed {s}: {type(exc).__name__}: {exc}") from exc
            self.outcome.take(s, record, self.on_result, self.progress)


class _RayRun:
    def __init__(self, ray, factory, seeds, workers, on_result, max_retries, chunk, progress, window=None,
                 here: _Here | None = None):
        self.ray = ray
        # One CPU each, no restarts or task retries by Ray: a dead actor's chunk is ours to place again.
        self.actor_class = ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(GameActor)
        self.idle = idle_actors(ray)  # taken before new ones are made; given back as the queue empties
        self.factory_ref = ray.put(factory)
        self.n_workers, self.on_result, self.progress = workers, on_result, progress
        self.max_retries = max_retries
        self.queue = deque(seeds[i : i + chunk] for i in range(0, len(seeds), chunk))
        self.attempts = dict.fromkeys(seeds, 0)
        self.outcome = RunOutcome({}, [], 0)
        self.pending: dict = {}   # object ref -> (actor, the chunk it plays, or None for its start)
        self.actors: list = []
        self.pids: dict = {}      # actor -> its process id, once it has started
        self.replacements = workers * (max_retries + 1)  # actors started in place of dead ones, at most
        self.window = window
        self.waiting: list = []   # actors the window holds back, idle
        self.here = here          # this process, playing while no actor has started
        if here is not None:
            self.outcome = here.outcome  # and what it played before Ray's runtime was up

    def run(self) -> RunOutcome:
        ray = self.ray
        try:
            for _ in range(self.n_workers):
                self._start_actor()
            last_event = time.monotonic()
            while self._busy() or (self.queue and (self.pending or self.waiting)):
                self._release_waiting()
                timeout = 0.05 if self.waiting else 1.0 if self.window is not None else 10.0
                if self.here is not None and self.queue and not self.pids:  # no actor has started yet
                    self.here.play(self.queue.popleft())
                    timeout = 0.0
                done, _ = ray.wait(list(self.pending), num_returns=1, timeout=timeout)
                if not done:
                    if not self._busy() and time.monotonic() - last_event > STALL_S:
                        self._give_up(f"no Ray worker could start in {STALL_S:.0f} s")
                    continue
                last_event = time.monotonic()
                ref = done[0]
                actor, task = self.pending.pop(ref)
                try:
                    value = ray.get(ref)
                except (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError,
                        ray.exceptions.NodeDiedError, ray.exceptions.ObjectLostError) as exc:
                    self._lost(actor, task, exc)
                    continue
                except ray.exceptions.RayTaskError as exc:  # a bug, not a death: the run stops with it
                    where = "while starting a worker" if task is None else f"in game seed {task[0]}"
                    if task is not None and len(task) > 1:
                        where = f"in one of the games seeds {seed_list(task)}"
                    raise RayGameError(f"a game raised {where}: {exc}") from None
                if task is None:
                    self.pids[actor] = value
                else:
                    for s, record in value:
                        self._accept(s, record)
                self._give_task(actor)
            if self.queue:  # every actor dead and no more replacements
                self._give_up(f"no Ray worker left after {self.outcome.lost_workers} deaths")
            for actor in [a for a, task in self.pending.values() if task is None]:
                self._retire(actor, keep=True)  # still starting (this process played the games): kept
            self.outcome.missing.sort()
            return self.outcome
        finally:
            for a in self.actors:
                ray.kill(a, no_restart=True)
            self.actors = []

    def _busy(self) -> bool:
        return any(task is not None for _, task in self.pending.values())

    def _start_actor(self) -> None:
        actor = self.idle.pop() if self.idle else self.actor_class.remote()
        self.actors.append(actor)
        self.pending[actor.start.remote(self.factory_ref)] = (actor, None)

    def _release_waiting(self) -> None:
        if self.window is None:
            return
        self.window.raise_if_cancelled()
        waiting, self.waiting = self.waiting, []
        for actor in waiting:
            self._give_task(actor)

    def _give_task(self, actor) -> None:
        if self.queue and self.window is not None and not self.window.admits(self.queue[0][0]):
            self.waiting.append(actor)  # held back by the window; offered again as the window moves
        elif self.queue:
            task = self.queue.popleft()
            self.pending[actor.play.remote(task)] = (actor, task)
        else:
            self._retire(actor, keep=True)

    def _retire(self, actor, keep: bool = False) -> None:
        """The actor leaves the run: kept idle for the process's next run, or ended."""
        if keep:
            self.idle.append(actor)
        else:
            self.ray.kill(actor, no_restart=True)
        self.actors.remove(actor)
        if actor in self.waiting:
            self.waiting.remove(actor)
        self.pids.pop(actor, None)

    def _lost(self, actor, task: list[int] | None, exc: Exception) -> None:
        pid = self.pids.get(actor)
        self._retire(actor)
        self.outcome.lost_workers += 1
        task = task or []
        again = [s for s in task if self.attempts[s] < self.max_retries]
        given_up = [s for s in task if self.attempts[s] >= self.max_retries]
        for s in task:
            self.attempts[s] += 1
        who = "a Ray worker" + ("" if pid is None else f" (pid {pid})")
        what = f"playing seeds {seed_list(task)}" if task else "before its first game"
        print(f"warning: {who} died ({type(exc).__name__}) {what}"
              + (f"; played again: {seed_list(again)}" if again else "")
              + (f"; given up after {self.max_retries} retries: {seed_list(given_up)}" if given_up else ""),
              file=sys.stderr)
        self.outcome.missing += given_up
        self.queue.extendleft([s] for s in reversed(again))  # one at a time: a seed that kills its actor
        # takes no other with it
        if self.queue and len(self.actors) < self.n_workers and self.replacements > 0:
            self.replacements -= 1
            self._start_actor()

    def _give_up(self, why: str) -> None:
        left = sorted(s for task in self.queue for s in task)
        print(f"warning: {why}; seeds not played: {seed_list(left)}", file=sys.stderr)
        self.outcome.missing += left
        self.queue.clear()

    def _accept(self, seed: int, record: dict) -> None:
        if seed in self.attempts:
            self.outcome.take(seed, record, self.on_result, self.progress)

