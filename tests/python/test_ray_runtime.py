"""The Ray runtime a command starts for itself (ray_backend): a light one - the GCS, a raylet, its two
agents and the actors' workers; no dashboard server, autoscaler monitor or log monitor - that leaves
no process behind when the command ends; and the engine's games played by the command itself while
that runtime starts, the robot's on the actors. Each runs in a process of its own (a runtime of its
own per process), every Ray process on 127.0.0.1, usage stats off."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

from baxter2048.evaluate import evaluate

ENV = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
ENV.pop("RAY_ADDRESS", None)
NOT_STARTED = ("dashboard/dashboard.py", "autoscaler/_private/monitor.py", "_private/log_monitor.py")


def _descendants(root: int) -> dict[int, str]:
    """pid -> command line of every live process below `root`."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rpartition(")")[2].split()
            except OSError:
                continue
            if fields[0] != "Z":
                children.setdefault(int(fields[1]), []).append(int(entry))
    out, todo = {}, list(children.get(root, []))
    while todo:
        pid = todo.pop()
        todo += children.get(pid, [])
        text = _cmdline(pid)
        if text is not None:
            out[pid] = text
    return out


def _cmdline(pid: int) -> str | None:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return None


def _alive(pid: int, cmdline: str) -> bool:
    """The process is still there (not a zombie, and not another process that took its number)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rpartition(")")[2].split()[0]
    except OSError:
        return False
    return state != "Z" and _cmdline(pid) == cmdline


def test_the_runtime_a_command_starts_is_light_and_leaves_no_process_behind(tmp_path):
    out = tmp_path / "e.json"
    cmd = [sys.executable, "-c", "import sys; from baxter2048 import cli; sys.exit(cli.main(sys.argv[1:]))",
           "evaluate", "--agent", "random", "--games", "40", "--seed", "5", "--backend", "ray", "--workers", "2",
           "--quiet", "--json", str(out)]
    p = subprocess.Popen(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen: dict[int, str] = {}
    while p.poll() is None:
        seen.update(_descendants(p.pid))
        time.sleep(0.02)
    err = p.stderr.read()
    assert p.returncode == 0, err[-3000:]
    assert json.loads(out.read_text())["complete"]
    lines = list(seen.values())
    assert any("gcs_server" in c for c in lines) and any("/raylet " in c for c in lines), lines
    for name in NOT_STARTED:
        assert not [c for c in lines if name in c], f"{name} was started"
    left = {pid: c for pid, c in seen.items() if _alive(pid, c)}
    assert not left, f"left running after the command ended: {left}"


PLAYED_WHERE = """
import json, os, sys
from baxter2048.evaluate import executor, ray_backend

def pid_factory():
    pid = os.getpid()
    return lambda seed: {"seed": seed, "pid": pid}

ray_backend.connect_early(None, 2, ())
engine = executor.run_games(pid_factory, range(8), workers=2, backend="ray", inline=True)
robot = executor.run_games(pid_factory, range(100, 104), workers=2, backend="ray")
print(json.dumps({"driver": os.getpid(), "engine": engine.results, "robot": robot.results}))
"""


def test_a_commands_engine_games_are_played_here_while_its_runtime_starts_and_the_robots_on_actors():
    p = subprocess.run([sys.executable, "-c", PLAYED_WHERE], env=ENV, capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr[-3000:]
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert sorted(int(s) for s in got["engine"]) == list(range(8))
    assert sorted(int(s) for s in got["robot"]) == list(range(100, 104))
    assert got["driver"] in {r["pid"] for r in got["engine"].values()}, "no engine game played by the command"
    assert got["driver"] not in {r["pid"] for r in got["robot"].values()}, "a robot game played by the command"


def test_engine_figures_played_partly_here_equal_the_local_backends(tmp_path):
    out = tmp_path / "e.json"
    cmd = [sys.executable, "-c", "import sys; from baxter2048 import cli; sys.exit(cli.main(sys.argv[1:]))",
           "evaluate", "--agent", "dqn", "--games", "6", "--seed", "11", "--max-moves", "60", "--backend", "ray",
           "--workers", "2", "--quiet", "--json", str(out)]
    p = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    got = json.loads(out.read_text())
    local = json.loads(json.dumps(evaluate("dqn", 6, 11, workers=1, max_moves=60, progress=False)))
    assert _without_timing(got) == _without_timing(local)


def _without_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if not k.endswith("_s") and not k.startswith("seconds")}


FORKED = """
import json, os, sys
from baxter2048.evaluate import executor, ray_backend

def parent_factory():
    return lambda seed: {"seed": seed, "pid": os.getpid(), "parent": os.getppid(),
                         "imported": "baxter2048.evaluate.engine" in sys.modules}

ray_backend.connect_early(None, 2, ("baxter2048.evaluate.engine",))
out = executor.run_games(parent_factory, range(100, 104), workers=2, backend="ray")
template = ray_backend._OWN["template"].pid
print(json.dumps({"template": template, "robot": out.results}))
"""


def test_a_commands_workers_are_forked_from_a_process_that_imported_the_games_modules():
    p = subprocess.run([sys.executable, "-c", FORKED], env=ENV, capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr[-3000:]
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert sorted(int(s) for s in got["robot"]) == list(range(100, 104))
    assert {r["parent"] for r in got["robot"].values()} == {got["template"]}, "a worker not forked from the template"
    assert all(r["imported"] for r in got["robot"].values())
    assert not os.path.exists(f"/proc/{got['template']}/cmdline"), "the template outlived the command"
