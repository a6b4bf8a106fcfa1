"""--backend ray: the same figures as the local backend, a worker killed mid-run losing no game on a
two-node Ray cluster on the loopback address, and an address where nothing answers failing at once.

Every Ray process here listens on 127.0.0.1 only (ray_backend.keep_loopback), with usage stats off;
the cluster is two bounded `ray start --block` processes in sessions of their own, ended by their
process groups whatever happens (not `ray stop`, which would end every Ray process on the machine)."""

from __future__ import annotations

import functools
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from baxter2048.evaluate import evaluate, executor, robot
from baxter2048.evaluate.ray_backend import RayConnectError, idle_actors, import_ray, run_games_ray

# ray_backend has set RAY_USAGE_STATS_ENABLED=0 before Ray is imported; this file's factories travel by value
import_ray().cloudpickle.register_pickle_by_value(sys.modules[__name__])

# `ray start` through Ray's own command line, a loopback node address kept as it is
RAY_CLI = ("from baxter2048.evaluate.ray_backend import keep_loopback; keep_loopback(); "
           "from ray.scripts.scripts import main; main()")
TIMING = {"timings", "solve_s_median", "solve_s_max", "decision_s", "wall_s", "eval_wall_s", "time_split_s",
          "seconds", "worker", "worker_rss", "lost_workers", "made_by"}


@pytest.fixture(scope="module", autouse=True)
def _ray_shut_down_after():
    """The Ray runtime these tests start is kept by the process (ray_backend.connect): not past them."""
    yield
    import ray

    ray.shutdown()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def without_timing(x):
    """The JSON without what depends on the machine's speed or the worker processes."""
    if isinstance(x, dict):
        return {k: without_timing(v) for k, v in x.items()
                if k not in TIMING and not k.endswith("_s") and not k.startswith("seconds")}
    if isinstance(x, list):
        return [without_timing(v) for v in x]
    return x


def test_engine_figures_on_ray_equal_the_local_backends():
    ray_out = evaluate("random", 200, 4242, workers=2, progress=False, backend="ray")
    local_out = evaluate("random", 200, 4242, workers=1, progress=False, backend="local")
    assert ray_out["complete"] and ray_out["games"] == 200
    assert without_timing(ray_out) == without_timing(local_out)


def test_an_address_where_nothing_answers_fails_within_seconds_naming_it():
    address = f"127.0.0.1:{free_port()}"
    t0 = time.monotonic()
    with pytest.raises(RayConnectError, match=address):
        run_games_ray(_no_factory, [1, 2], workers=1, address=address)
    assert time.monotonic() - t0 < 10


@pytest.mark.parametrize("argv", [
    ["evaluate", "--games", "2", "--quiet", "--backend", "ray"],
    ["swipes", "--trials", "1", "--backend", "ray"],
    ["train-dqn", "--sweep", "seed=0,1", "--steps", "10"],
    ["train-digits", "--tiles", "16", "--backend", "ray", "--no-progress"],
])
def test_each_command_refuses_an_address_where_nothing_answers_naming_it(argv, capsys, tmp_path):
    from baxter2048 import cli

    address = f"127.0.0.1:{free_port()}"
    t0 = time.monotonic()
    assert cli.main([*argv, "--address", address, *(["--out", str(tmp_path / "dqn.pt")] if "--sweep" in argv
                                                      else [])]) == 2
    assert address in capsys.readouterr().err and time.monotonic() - t0 < 10


def test_address_auto_without_a_cluster_says_how_to_start_one(tmp_path, monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    monkeypatch.setenv("RAY_TMPDIR", str(tmp_path))  # where Ray looks for the cluster `ray start` made
    with pytest.raises(ValueError, match="ray start --head"):
        run_games_ray(_no_factory, [1], workers=1, address="auto")


def _no_factory():
    raise AssertionError("no game may start without a cluster")


# --- a two-node cluster on 127.0.0.1 ------------------------------------------------------------
class LoopbackCluster:
    """A Ray head and a second node of one CPU each, as two `ray start --block` processes."""

    def __init__(self, root: Path):
        self.root = root
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        token = root / "token"
        token.write_text(secrets.token_hex(16))
        self.env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "RAY_AUTH_MODE": "token",
                    "RAY_AUTH_TOKEN_PATH": str(token)}
        self.env.pop("RAY_ADDRESS", None)
        self.env.pop("RAY_AUTH_TOKEN", None)
        self.procs: list[subprocess.Popen] = []

    def _start(self, name: str, *args: str) -> subprocess.Popen:
        ports = []
        for flag in ("--node-manager-port", "--object-manager-port", "--metrics-export-port",
                     "--dashboard-agent-listen-port", "--dashboard-agent-grpc-port", "--runtime-env-agent-port"):
            ports += [flag, str(free_port())]
        cmd = [sys.executable, "-c", RAY_CLI, "start", *args, "--node-ip-address", "127.0.0.1", "--num-cpus", "1",
               "--object-store-memory", str(100 * 1024**2), "--disable-usage-stats", "--include-log-monitor",
               "false", "--block", *ports]
        log = open(self.root / f"{name}.log", "w")
        p = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.procs.append(p)
        return p

    def _wait_started(self, name: str, p: subprocess.Popen, timeout_s: float = 60) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if "Ray runtime started" in (self.root / f"{name}.log").read_text():
                return
            if p.poll() is not None:
                break
            time.sleep(0.2)
        raise RuntimeError(f"ray start ({name}) did not start:\n" + (self.root / f"{name}.log").read_text()[-3000:])

    def start(self) -> None:
        head = self._start("head", "--head", "--port", str(self.port), "--include-dashboard", "false",
                           "--temp-dir", str(self.root / "ray"))
        self._wait_started("head", head)
        self.node = self._start("node", "--address", self.address)
        self._wait_started("node", self.node)

    def actors_on_node(self, what: str = "ray::GameActor") -> list[tuple[int, str]]:
        """(pid, title) of the second node's worker processes whose title starts with `what`."""
        out = []
        for d in Path("/proc").iterdir():
            if not d.name.isdigit():
                continue
            try:
                if os.getsid(int(d.name)) != self.node.pid:
                    continue
                title = (d / "cmdline").read_bytes().split(b"\0")[0].decode(errors="replace")
            except (OSError, ProcessLookupError):
                continue
            if title.startswith(what):
                out.append((int(d.name), title))
        return out

    def stop(self) -> None:
        for p in reversed(self.procs):
            for sig, wait_s in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    p.wait(wait_s)
                    if sig == signal.SIGTERM:
                        os.killpg(p.pid, signal.SIGKILL)  # what the node left behind in its group
                    break
                except subprocess.TimeoutExpired:
                    continue
                except ProcessLookupError:
                    break


def _evaluate_cmd(root: Path, address: str) -> list[str]:
    return [sys.executable, "-m", "baxter2048.cli", "evaluate", "--robot", "--agent", "random", "--games", "4",
            "--seed", "7100", "--max-moves", "8", "--workers", "2", "--quiet", "--json", str(root / "ray.json"),
            "--records", str(root / "ray.jsonl"), "--backend", "ray", "--address", address]


def test_a_worker_killed_mid_run_on_a_two_node_cluster_loses_no_game():
    root = Path(tempfile.mkdtemp(prefix="bxr", dir="/tmp"))  # short: Ray's socket paths must fit
    cluster = LoopbackCluster(root)
    killed: list[tuple[int, str]] = []
    try:
        cluster.start()
        driver = subprocess.Popen(_evaluate_cmd(root, cluster.address),
                                  env=cluster.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 120
        playing_since: dict[int, float] = {}
        while driver.poll() is None and not killed and time.monotonic() < deadline:
            now = time.monotonic()
            for pid, title in cluster.actors_on_node():
                if title.endswith(".play"):
                    # engine games are over in milliseconds: a game still on after a second is a robot's
                    if now - playing_since.setdefault(pid, now) > 1.0:
                        os.kill(pid, signal.SIGKILL)
                        killed.append((pid, title))
                        break
                else:
                    playing_since.pop(pid, None)
            time.sleep(0.1)
        try:
            out, _ = driver.communicate(timeout=max(5.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            driver.kill()
            out, _ = driver.communicate()
            pytest.fail(f"the evaluation on the cluster did not end:\n{out[-3000:]}")
        assert killed, f"no robot game was seen playing on the second node:\n{out[-3000:]}"
        assert driver.returncode == 0, out[-3000:]
        ray_json = json.loads((root / "ray.json").read_text())
        lines = (root / "ray.jsonl").read_text().splitlines()
    finally:
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)
    assert ray_json["complete"] and ray_json["missing_seeds"] == []
    assert ray_json["lost_workers"] >= 1, "the killed worker was not seen as lost"
    seeds = [json.loads(line)["seed"] for line in lines]
    assert sorted(seeds) == [7100, 7101, 7102, 7103], "a game missing or counted twice in --records"
    local_json = json.loads(json.dumps(robot.evaluate("random", 4, 7100, workers=2, max_moves=8, progress=False)))
    assert without_timing(ray_json) == without_timing(local_json)


def test_ray_backend_is_chosen_through_the_executor_and_streams_every_seed_once():
    seen = []
    out = executor.run_games(_echo_factory, range(10, 30), workers=2, backend="ray", chunk=3,
                             on_result=lambda s, r: seen.append(s))
    assert sorted(seen) == list(range(10, 30)) and len(seen) == 20
    assert out.complete and out.lost_workers == 0
    assert all(out.results[s]["seed"] == s for s in range(10, 30))
    assert len({r["pid"] for r in out.results.values()}) <= 2  # the factory's player reused for many games


def _echo_factory():
    pid = os.getpid()
    return lambda seed: {"seed": seed, "pid": pid}


def _tagged_factory(tag: str):
    pid = os.getpid()
    return lambda seed: {"seed": seed, "pid": pid, "tag": tag}


def test_a_later_run_of_the_process_starts_on_the_actors_of_the_one_before_with_its_own_player():
    first = executor.run_games(functools.partial(_tagged_factory, "engine"), range(6), workers=2, backend="ray")
    # the first run's actors, kept idle: those that played and any still starting when its games ran out
    ray = import_ray()
    kept = {ray.get(a.warm.remote(())) for a in idle_actors(ray)}
    second = executor.run_games(functools.partial(_tagged_factory, "robot"), range(6), workers=2, backend="ray")
    assert {r["tag"] for r in first.results.values()} == {"engine"}
    assert {r["tag"] for r in second.results.values()} == {"robot"}
    assert {r["pid"] for r in first.results.values()} <= kept and len(kept) == 2
    assert {r["pid"] for r in second.results.values()} <= kept
    assert second.lost_workers == 0


def _raising_factory():
    def play(seed):
        if seed == 3:
            raise ValueError("seed 3 is bad")
        return {"seed": seed}

    return play


def test_a_game_that_raises_on_ray_stops_the_run_with_its_error():
    with pytest.raises(executor.GameError, match="seed 3 is bad"):
        executor.run_games(_raising_factory, range(6), workers=2, backend="ray")


def _marking_player(root: str):
    def play(i: int):
        Path(root, str(i)).touch()
        return i

    return play


def test_items_mapped_on_ray_come_in_order_never_more_than_the_window_ahead(tmp_path):
    window = 3
    for i, item in enumerate(executor.map_in_order(functools.partial(_marking_player, str(tmp_path)), 12, workers=2,
                                                   backend="ray", window=window)):
        assert item == i
        assert max(int(p.name) for p in tmp_path.iterdir()) < i + 1 + window
        time.sleep(0.05)


def test_swipe_trials_on_ray_have_the_local_backends_outcomes(tmp_path):
    from baxter2048 import cli

    reports = {}
    for name, extra in (("local", []), ("ray", ["--backend", "ray", "--workers", "2"])):
        path = tmp_path / f"{name}.json"
        rc = cli.main(["swipes", "--direction", "right", "--trials", "4", "--seed", "3", "--max-iterations", "4",
                       "--json", str(path), *extra])
        assert rc in (0, 1)
        reports[name] = json.loads(path.read_text())
    assert reports["ray"]["trials"] == 4 and len(reports["ray"]["trial_details"]) == 4
    assert without_timing(reports["ray"]) == without_timing(reports["local"])


def test_a_ray_runtime_started_beside_the_commands_own_start_lives_to_its_last_game(tmp_path):
    """evaluate starts Ray in a thread while it loads the agent; Ray's processes die with the thread
    that started them (PR_SET_PDEATHSIG), so that thread must outlive the run. The robot's games: the
    engine's may all be played by the command itself while Ray starts (ray_backend's inline)."""
    out = tmp_path / "e.json"
    cmd = [sys.executable, "-c", "import sys; from baxter2048 import cli; sys.exit(cli.main(sys.argv[1:]))",
           "evaluate", "--robot", "--agent", "random", "--games", "2", "--seed", "5", "--max-moves", "3",
           "--backend", "ray", "--workers", "2", "--quiet", "--json", str(out)]
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    env.pop("RAY_ADDRESS", None)
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    got = json.loads(out.read_text())
    assert got["complete"] and got["robot"]["games"] == 2 and got["simulator"]["games"] == 2
    local = json.loads(json.dumps(robot.evaluate("random", 2, 5, workers=1, max_moves=3, progress=False)))
    assert without_timing(got) == without_timing(local)
