"""Ray against the local pool on this machine: `baxter2048 evaluate --robot --agent dqn --games 8
--max-moves 150` run whole, as a user runs it, with `--backend ray --workers 2`, `--backend ray
--workers 1` and `--backend local --workers 2`, the three interleaved round after round (each round in
another order) so that they share the machine's load alike. Per run: the command's wall time and
its two columns' (the engine's games, the robot's; the JSON's `wall_s`), the rest being the process's
own start and stop (Python's imports, Ray's runtime and its shutdown); the CPU seconds of the
command's processes (polled every 0.25 s, the driver, Ray's and the workers'); and what the rest of
the machine took meanwhile (its busy CPU seconds less the command's, the load average) and left idle:
with no CPU idle, a command's wall time is the share of the cores the other jobs left it, and its
CPU seconds are the figure to compare. The three JSONs must be equal, timing and worker fields
aside, and no process of a command may be left once it has ended (`left_running`). A Ray run's
engine games are played by the command while Ray's runtime starts; its robot column includes the
wait for the actors (their start and imports), as the local pool's includes its workers' start."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CONFIGS = {"ray2": ("ray", 2), "ray1": ("ray", 1), "local2": ("local", 2)}
TIMING = {"worker", "worker_rss", "lost_workers", "made_by"}  # and any key ending _s or starting seconds
POLL_S = 0.25


def _command(backend: str, workers: int, games: int, max_moves: int, seed: int, json_path: str) -> list[str]:
    exe = Path(sys.executable).with_name("baxter2048")
    head = [str(exe)] if exe.exists() else [sys.executable, "-m", "baxter2048"]
    return head + ["evaluate", "--robot", "--agent", "dqn", "--games", str(games), "--max-moves", str(max_moves),
                   "--seed", str(seed), "--backend", backend, "--workers", str(workers), "--quiet",
                   "--json", json_path]


TICK = os.sysconf("SC_CLK_TCK")


def _busy_s() -> float:
    """The machine's busy CPU seconds so far (/proc/stat: all but idle and iowait)."""
    with open("/proc/stat") as f:
        ticks = [int(x) for x in f.readline().split()[1:]]
    return (sum(ticks[:8]) - ticks[3] - ticks[4]) / TICK


def _processes() -> dict[int, tuple[int, float]]:
    """pid -> (parent pid, CPU seconds: user + system) of every process now (/proc/PID/stat)."""
    out = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rpartition(")")[2].split()
            except OSError:
                continue
            out[int(entry)] = (int(fields[1]), (int(fields[11]) + int(fields[12])) / TICK)
    return out


def _tree(root: int, procs: dict[int, tuple[int, float]]) -> list[int]:
    children: dict[int, list[int]] = {}
    for pid, (ppid, _) in procs.items():
        children.setdefault(ppid, []).append(pid)
    out, todo = [], [root]
    while todo:
        pid = todo.pop()
        out.append(pid)
        todo += children.get(pid, [])
    return [p for p in out if p in procs]


def _short_name(pid: int) -> str:
    """What a process of the command is: Ray's service or worker, or the command itself."""
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            text = f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return "?"
    exe = text.split(" ", 1)[0].rsplit("/", 1)[-1]
    if exe in ("raylet", "gcs_server"):
        return exe
    if "ray_zygote.py --serve" in text:
        return "ray template"  # the process Ray's workers are forked from (until a worker retitles itself)
    if text.startswith("ray::") or "default_worker" in text or "ray_zygote.py" in text:
        return "ray worker"  # an actor's process titles itself ray::...; before that, default_worker.py (or the
        # stand-in the raylet starts for a worker forked from the template)
    for key in ("dashboard", "log_monitor", "monitor.py", "runtime_env", "spawn_main", "evaluate"):
        if key in text:
            return key
    return exe or "?"


def _timed(cmd: list[str]) -> dict:
    """Runs `cmd`, polling its process tree's CPU times, and the machine's busy time around it."""
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    cpu_of: dict[int, float] = {}
    name_of: dict[int, str] = {}
    loads = [os.getloadavg()[0]]
    busy0, t0 = _busy_s(), time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    last_load = t0
    while proc.poll() is None:
        procs = _processes()
        for pid in _tree(proc.pid, procs):
            cpu_of[pid] = max(cpu_of.get(pid, 0.0), procs[pid][1])
            if name_of.get(pid, "ray template") == "ray template":  # a forked worker retitles itself
                name_of[pid] = _short_name(pid)
        if time.perf_counter() - last_load > 5.0:
            loads.append(os.getloadavg()[0])
            last_load = time.perf_counter()
        time.sleep(POLL_S)
    wall = time.perf_counter() - t0
    busy = _busy_s() - busy0
    left = sorted(f"{pid} {name_of.get(pid, '?')}" for pid in cpu_of if pid != proc.pid and _running(pid, name_of))
    err = proc.stderr.read()
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {err[-2000:]}")
    loads.append(os.getloadavg()[0])
    ours = sum(cpu_of.values())
    by_name: dict[str, float] = {}
    for pid, cpu in cpu_of.items():
        by_name[name_of.get(pid, "?")] = by_name.get(name_of.get(pid, "?"), 0.0) + cpu
    others = max(0.0, busy - ours)
    return {"wall_s": wall, "cpu_s": ours, "cpu_s_by_process": dict(sorted(by_name.items(), key=lambda kv: -kv[1])),
            "others_cpu_s": others, "others_share": others / ((os.cpu_count() or 1) * wall),
            "idle_share": max(0.0, 1.0 - busy / ((os.cpu_count() or 1) * wall)),  # ~0: the command got what was left
            "load_mean": statistics.fmean(loads), "load_max": max(loads),
            "left_running": left}  # the command's processes still there once it has ended: none


def _running(pid: int, name_of: dict[int, str]) -> bool:
    """`pid` is still one of the command's processes (not a zombie, nor a new process under its number)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rpartition(")")[2].split()[0]
    except OSError:
        return False
    return state != "Z" and _short_name(pid) == name_of.get(pid)


def _without_timing(x):
    if isinstance(x, dict):
        return {k: _without_timing(v) for k, v in x.items()
                if k not in TIMING and not k.endswith("_s") and not k.startswith("seconds")}
    if isinstance(x, list):
        return [_without_timing(v) for v in x]
    return x


def run_benchmark(quick: bool = False, seed: int = 0, rounds: int | None = None, games: int | None = None,
                  max_moves: int | None = None) -> dict:
    rounds = rounds or (1 if quick else 2)
    games = games or (4 if quick else 8)
    max_moves = max_moves or (40 if quick else 150)
    names = list(CONFIGS)
    runs: dict[str, list[dict]] = {n: [] for n in names}
    outputs: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            order = names[r % len(names):] + names[:r % len(names)]
            for name in order:
                backend, workers = CONFIGS[name]
                path = os.path.join(tmp, f"{name}.json")
                res = _timed(_command(backend, workers, games, max_moves, seed, path))
                with open(path) as f:
                    out = json.load(f)
                res.update(simulator_s=out["wall_s"]["simulator"], robot_s=out["wall_s"]["robot"])
                res["start_stop_s"] = res["wall_s"] - res["simulator_s"] - res["robot_s"]
                res["round"] = r
                runs[name].append(res)
                outputs.setdefault(name, out)
                print(f"  round {r + 1}/{rounds} {name}: {res['wall_s']:.1f} s (robot games {res['robot_s']:.1f} s), "
                      f"others took {100 * res['others_share']:.0f} % of the CPUs, load {res['load_mean']:.1f}",
                      file=sys.stderr, flush=True)
    equal = all(_without_timing(outputs[n]) == _without_timing(outputs[names[0]]) for n in names)
    median = {n: {k: statistics.median(run[k] for run in runs[n])
                  for k in ("wall_s", "robot_s", "simulator_s", "start_stop_s", "cpu_s", "others_share", "idle_share")}
              for n in names}
    return {
        "games": games, "max_moves": max_moves, "seed": seed, "rounds": rounds, "cpus": os.cpu_count(),
        "runs": runs, "median": median, "jsons_equal": equal,
        "ray2_vs_ray1": {k: median["ray1"][k] / median["ray2"][k] for k in ("wall_s", "robot_s")},
        "ray2_vs_local2": {k: median["ray2"][k] / median["local2"][k] - 1 for k in ("wall_s", "robot_s")},
    }


def format_result(res: dict) -> str:
    lines = [f"evaluate --robot --agent dqn --games {res['games']} --max-moves {res['max_moves']} "
             f"--seed {res['seed']}, {res['rounds']} rounds interleaved, medians",
             f"{'':>7} {'whole s':>8} {'robot s':>8} {'engine s':>9} {'start+stop s':>13} {'CPU s':>7} "
             f"{'others %':>9} {'idle %':>7}"]
    for name, m in res["median"].items():
        lines.append(f"{name:>7} {m['wall_s']:>8.1f} {m['robot_s']:>8.1f} {m['simulator_s']:>9.1f} "
                     f"{m['start_stop_s']:>13.1f} {m['cpu_s']:>7.1f} {100 * m['others_share']:>9.0f} "
                     f"{100 * m['idle_share']:>7.0f}")
    a, b = res["ray2_vs_ray1"], res["ray2_vs_local2"]
    lines.append(f"ray 2 workers against 1: {a['wall_s']:.2f}x whole, {a['robot_s']:.2f}x robot games")
    lines.append(f"ray 2 workers against local 2: {100 * b['wall_s']:+.1f} % whole, {100 * b['robot_s']:+.1f} % robot "
                 "games")
    lines.append(f"JSONs equal (timing and worker fields aside): {res['jsons_equal']}")
    left = [f"{name} round {run['round'] + 1}: {p}" for name, runs in res["runs"].items() for run in runs
            for p in run.get("left_running", [])]
    lines.append("processes left running after a command: " + ("; ".join(left) if left else "none"))
    return "\n".join(lines)
