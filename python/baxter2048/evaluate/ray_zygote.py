"""Ray workers forked from a process that has imported Ray and the games' modules already.

A Ray worker started the usual way is a fresh Python that imports Ray (~0.7 CPU s) and then, for
its first game, torch and the robot (~2 CPU s more). A runtime of its own (ray_backend) instead
starts one *template* process with those imports done (`serve`), and gives the raylet this file as
its workers' entry point: each worker the raylet starts (a small Python that imports neither) hands
its arguments, environment, working directory and standard streams to the template, which forks a
child that runs Ray's default_worker with them. The raylet knows a worker by the process id it
registers with (the child's); the process it started stays as the child's stand-in: it passes
SIGTERM and SIGINT on, and ends with the child's exit status. The child ends when its stand-in does
(their connection closes: the raylet ends a worker's process group), and every child with the
template, which ends with the process that started it. A worker of another job or raylet than the
template's, or one with no template to reach, starts the usual way.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import socket
import sys
import threading

ADDRESS_VARIABLE = "BAXTER2048_RAY_TEMPLATE"  # the template's socket, in the raylet's environment
# Ray's C++ core reads its settings from the environment once, when it loads (the template's then): a
# worker is forked only where its Ray variables (its job, its raylet's pid) are the template's.
RAY_PREFIX = "RAY_"
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
_HEADER = 8
_PR_SET_PDEATHSIG = 1


def default_worker_path() -> str:
    import importlib.util

    return os.path.join(importlib.util.find_spec("ray").submodule_search_locations[0], "_private", "workers",
                        "default_worker.py")


def _die_with_parent() -> None:
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def _recv_exact(conn: socket.socket, n: int) -> bytes:
    out = b""
    while len(out) < n:
        part = conn.recv(n - len(out))
        if not part:
            raise EOFError
        out += part
    return out


# --- the worker the raylet starts: a stand-in ---------------------------------------------------
def stand_in(argv: list[str]) -> None:
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        conn.connect(os.environ[ADDRESS_VARIABLE])
    except (KeyError, OSError):
        worker = default_worker_path()
        os.execv(sys.executable, [sys.executable, worker, *argv])
    payload = json.dumps({"argv": argv, "env": dict(os.environ), "cwd": os.getcwd()}).encode()
    socket.send_fds(conn, [len(payload).to_bytes(_HEADER, "little"), payload], [0, 1, 2])
    try:
        child = int.from_bytes(_recv_exact(conn, _HEADER), "little", signed=True)
    except (EOFError, OSError):
        child = -1
    if child < 0:  # refused (another job's worker), or the template ended before forking
        conn.close()
        os.execv(sys.executable, [sys.executable, default_worker_path(), *argv])
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda signum, frame: os.kill(child, signum))
    try:
        status = int.from_bytes(_recv_exact(conn, _HEADER), "little", signed=True)
    except (EOFError, OSError):
        status = 1  # the template ended (and its children with it)
    os._exit(status & 0xFF if status >= 0 else 128 + (-status & 0x7F))


# --- the template -------------------------------------------------------------------------------
def serve(listening: int, modules: list[str]) -> None:
    """Imports Ray and `modules`, then forks a Ray worker for every stand-in that connects to the
    socket `listening` (made by the parent, so that a stand-in that comes before the imports end
    waits in its backlog)."""
    _die_with_parent()
    for name in THREAD_VARIABLES:  # one worker, one core: before torch or OpenCV is imported
        os.environ.setdefault(name, "1")
    ray_env = _ray_variables(os.environ)
    import ray  # noqa: F401
    import ray._private.node  # noqa: F401 - what default_worker imports
    import ray.actor  # noqa: F401

    for name in modules:
        importlib.import_module(name)
    server = socket.socket(fileno=listening)
    server.settimeout(0.2)
    waiting: dict[int, socket.socket] = {}  # child pid -> its stand-in's connection
    while True:
        _reap(waiting)
        try:
            conn, _ = server.accept()
        except TimeoutError:
            continue
        conn.settimeout(None)
        try:
            header, fds, _, _ = socket.recv_fds(conn, _HEADER, 3)
            request = json.loads(_recv_exact(conn, int.from_bytes(header, "little")))
        except (OSError, ValueError, EOFError):
            conn.close()
            continue
        if _ray_variables(request["env"]) != ray_env:
            _refuse(conn, fds)  # another job's worker, or another raylet's
            continue
        pid = os.fork()
        if pid == 0:
            server.close()
            _run_worker(request, fds, conn)  # never returns
        for fd in fds:
            os.close(fd)
        waiting[pid] = conn
        try:
            conn.sendall(pid.to_bytes(_HEADER, "little", signed=True))
        except OSError:
            os.kill(pid, signal.SIGKILL)


def _ray_variables(env) -> dict:
    return {k: v for k, v in env.items() if k.startswith(RAY_PREFIX)}


def _refuse(conn: socket.socket, fds: list[int]) -> None:
    for fd in fds:
        os.close(fd)
    try:
        conn.sendall((-1).to_bytes(_HEADER, "little", signed=True))
    except OSError:
        pass
    conn.close()


def _reap(waiting: dict[int, socket.socket]) -> None:
    while waiting:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        conn = waiting.pop(pid, None)
        if conn is not None:
            try:
                conn.sendall(os.waitstatus_to_exitcode(status).to_bytes(_HEADER, "little", signed=True))
            except OSError:
                pass
            conn.close()


def _run_worker(request: dict, fds: list[int], conn: socket.socket) -> None:
    _die_with_parent()
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGCHLD):
        signal.signal(sig, signal.SIG_DFL)
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    os.environ.clear()
    os.environ.update(request["env"])
    os.chdir(request["cwd"])
    threading.Thread(target=_end_with_stand_in, args=(conn,), daemon=True).start()
    worker = default_worker_path()
    sys.argv = [worker, *request["argv"]]
    import runpy

    try:
        runpy.run_path(worker, run_name="__main__")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
        os._exit(code)
    except BaseException:  # noqa: BLE001 - as a Python worker that raised
        import traceback

        traceback.print_exc()
        os._exit(1)
    os._exit(0)


def _end_with_stand_in(conn: socket.socket) -> None:
    try:
        while conn.recv(1):
            pass
    except OSError:
        pass
    os.kill(os.getpid(), signal.SIGKILL)


# --- the parent's side ----------------------------------------------------------------------------
def listen() -> tuple[socket.socket, str]:
    """The template's socket, listening (stand-ins that come before the template is up wait in its
    backlog), and its address."""
    import tempfile

    address = os.path.join(tempfile.mkdtemp(prefix="baxter2048-ray-"), "template")
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(address)
    server.listen(64)
    return server, address


def start_template(server: socket.socket, modules: tuple[str, ...], ray_variables: dict[str, str]):
    """The template process (`serve`) on `server` (closed here), with `ray_variables` (the workers'
    job and raylet pid, as the raylet sets them); it ends with the thread that calls this
    (PR_SET_PDEATHSIG), or when killed."""
    import subprocess

    try:
        return subprocess.Popen([sys.executable, __file__, "--serve", str(server.fileno()), ",".join(modules)],
                                stdin=subprocess.DEVNULL, pass_fds=(server.fileno(),),
                                env={**os.environ, **ray_variables})
    finally:
        server.close()


if __name__ == "__main__":
    if sys.argv[1:2] == ["--serve"]:
        serve(int(sys.argv[2]), [m for m in sys.argv[3].split(",") if m])
    else:
        stand_in(sys.argv[1:])
