"""The inputs a user gets wrong and the workers that die, through the CLI and the API: each gets a clear
error at the door (what, where, the allowed range) or the right answer, under a time limit; none hangs,
crashes or is silently accepted. And a worker killed with SIGKILL mid `evaluate` (the engine's games and
the robot's) costs nothing: every seed exactly once, the figures of an uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time

import pytest
import torch
from baxter2048 import cli, evaluate
from baxter2048.evaluate import engine, executor
from baxter2048.evaluate.records import GameRecord, RunKey, read_records

LIMIT_S = 60  # a case that takes longer is a hang


def limit(seconds: float):
    """A case's own time limit, above LIMIT_S."""
    def mark(test):
        test.limit_s = seconds
        return test
    return mark


@pytest.fixture(autouse=True)
def time_limit(request):
    """Fails a case that runs past its limit."""
    limit = getattr(request.function, "limit_s", LIMIT_S)

    def expired(*_):
        raise TimeoutError(f"{request.node.name} ran past {limit} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, limit)
    yield
    signal.setitimer(signal.ITIMER_REAL, 0)
    signal.signal(signal.SIGALRM, previous)


def run_cli(capsys, *argv) -> tuple[int, str]:
    """(exit status, stderr) of `baxter2048 ARGV`; argparse's errors exit 2 too."""
    try:
        code = cli.main(list(argv))
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


def without_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in ("seconds_per_move", "lost_workers")}


# --- evaluate's options, at the door --------------------------------------------------------------
@pytest.mark.parametrize("argv, message", [
    (["--workers", "0"], "--workers: must be at least 1, got 0"),
    (["--workers", "-4"], "--workers: must be at least 1, got -4"),
    (["--workers", "two"], "--workers: must be a whole number, got 'two'"),
    (["--max-moves", "-5"], "--max-moves: must be at least -1 (-1: no limit"),
    (["--max-moves", "3.5"], "--max-moves: must be a whole number"),
    (["--games", "0"], "--games: must be at least 1, got 0"),
    (["--games", "-3"], "--games: must be at least 1, got -3"),
    (["--seed", "-1"], "--seed: must be at least 0, got -1"),
    (["--seed", str(2**64)], "--seed: must be at most 2**64 - 1"),
    (["--seed", str(2**64 - 1), "--games", "2"], "--seed must be a whole number from 0 to 2**64 - 2"),
    (["--faults", "0.1"], "--faults is for robot games: add --robot"),
    (["--robot", "--faults", "1.5"], "--faults: must be a rate between 0 and 1, got 1.5"),
    (["--robot", "--faults", "-0.1"], "--faults: must be a rate between 0 and 1, got -0.1"),
    (["--robot", "--faults", "nan"], "--faults: must be a rate between 0 and 1, got nan"),
    (["--robot", "--faults", "often"], "--faults: must be a rate between 0 and 1, got 'often'"),
    (["--reality", "nominal"], "--reality is for robot games: add --robot"),
    (["--robot", "--reality", "stormy"], "unknown reality level 'stormy': the levels are ideal"),
    (["--robot", "--reality-seed", "-2"], "--reality-seed: must be at least 0, got -2"),
    (["--address", "10.0.0.1:6379"], "--address is the Ray cluster's: add --backend ray"),
    (["--backend", "spark"], "invalid choice: 'spark'"),
    (["--agent", "clever"], "unknown agent 'clever'"),
    (["--agent", "dqn:/nowhere/w.pt"], "DQN weights file not found: /nowhere/w.pt"),
])
def test_evaluate_refuses_a_bad_option_at_the_door(capsys, argv, message):
    code, err = run_cli(capsys, "evaluate", "--games", "2", "--quiet", *argv)
    assert code == 2 and message in err and "Traceback" not in err


@pytest.mark.parametrize("option, where, message", [
    ("--json", "missing/out.json", "the directory {tmp}/missing does not exist"),
    ("--json", ".", "is a directory; give a file name"),
    ("--json", "file.txt/out.json", "the directory {tmp}/file.txt does not exist"),
    ("--records", "missing/r.jsonl", "the directory {tmp}/missing does not exist"),
    ("--records", ".", "is a directory; give a file name"),
    ("--json", "/proc/version", "cannot be written"),
    ("--json", "r.jsonl --records {tmp}/r.jsonl", "--json and --records are the same file"),
])
def test_evaluate_checks_its_output_paths_before_any_game(capsys, tmp_path, monkeypatch, option, where, message):
    (tmp_path / "file.txt").write_text("a file")
    played = []
    monkeypatch.setattr(executor, "run_games", lambda *a, **k: played.append(1))
    path, *more = (where if where.startswith("/") else str(tmp_path / where)).format(tmp=tmp_path).split()
    code, err = run_cli(capsys, "evaluate", "--games", "2", "--quiet", option, path, *more)
    assert code == 2 and message.format(tmp=tmp_path) in err and not played


def test_evaluate_refuses_a_robot_faults_rate_and_a_bad_records_file_before_the_engines_games(capsys, tmp_path,
                                                                                               monkeypatch):
    records = tmp_path / "r.jsonl"
    line = GameRecord(5, "random", 0, 0, 2, {2: 0}, 0.0, robot={},
                      made_by=RunKey.of("random", 5, robot=True, reality="ideal").made_by())
    records.write_text(json.dumps(line.to_json()) + "\n")
    played = []
    monkeypatch.setattr(executor, "run_games", lambda *a, **k: played.append(1))
    code, err = run_cli(capsys, "evaluate", "--robot", "--agent", "random", "--games", "2", "--seed", "5",
                        "--max-moves", "2", "--quiet", "--records", str(records))
    assert code == 2 and "holds games of another run (line 1: max-moves 5 here, 2 now)" in err and not played


def test_backend_ray_without_ray_says_how_to_install_it(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails
    code, err = run_cli(capsys, "evaluate", "--games", "2", "--quiet", "--backend", "ray")
    assert code == 2 and "--backend ray needs Ray: pip install 'baxter2048[ray]'" in err
    with pytest.raises(RuntimeError, match="needs Ray"):
        executor.run_games(engine.player, [1], workers=1, backend="ray")


def test_more_workers_than_cpus_is_a_warning_and_the_cpus_are_used(capsys, tmp_path):
    out = tmp_path / "r.json"
    code, err = run_cli(capsys, "evaluate", "--agent", "random", "--games", "6", "--seed", "3", "--workers", "1000",
                        "--quiet", "--json", str(out))
    cpus = executor.local_cpus()
    assert code == 0 and f"warning: --workers 1000 is more than this machine's {cpus} CPUs; using {cpus}" in err
    assert without_timing(json.loads(out.read_text())) == without_timing(evaluate.evaluate("random", 6, 3, 1,
                                                                                           progress=False))


@pytest.mark.parametrize("kwargs, message", [
    ({"games": 0}, "--games must be a whole number, at least 1, got 0"),
    ({"games": 2.5}, "--games must be a whole number, at least 1, got 2.5"),
    ({"workers": 0}, "--workers must be at least 1, got 0"),
    ({"max_moves": -5}, "--max-moves must be -1 (no limit) or a number of moves, 0 or more, got -5"),
    ({"seed": -1}, "--seed must be a whole number from 0"),
    ({"backend": "cluster"}, "unknown backend 'cluster': the backends are local, ray"),
])
def test_evaluate_api_refuses_bad_arguments(kwargs, message):
    args = {"agent": "random", "games": 2, "seed": 0, "workers": 1, "progress": False, **kwargs}
    with pytest.raises(ValueError) as exc:
        evaluate.evaluate(**args)
    assert message in str(exc.value)


def test_max_moves_minus_one_is_no_limit_and_zero_is_no_move():
    whole = evaluate.evaluate("random", 3, 9, progress=False)
    assert whole == {**evaluate.evaluate("random", 3, 9, max_moves=-1, progress=False),
                     "seconds_per_move": whole["seconds_per_move"]}
    assert whole["moves_per_game"] > 50
    assert evaluate.evaluate("random", 3, 9, max_moves=0, progress=False)["moves_per_game"] == 0


@pytest.mark.parametrize("kwargs, message", [
    ({"backend": "spark"}, "unknown backend 'spark': the backends are local, ray"),
    ({"workers": 0}, "--workers must be at least 1, got 0"),
    ({"chunk": 0}, "chunk must be at least 1, got 0"),
    ({"max_retries": -1}, "max_retries must be 0 or more, got -1"),
    ({"seeds": [1, 2, 1]}, "a seed is given more than once"),
])
def test_run_games_refuses_bad_arguments(kwargs, message):
    args = {"seeds": [1, 2], "workers": 1, **kwargs}
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        executor.run_games(engine.player, args.pop("seeds"), **args)


# --- records: what made them, resuming ------------------------------------------------------------
def lines(path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def test_plain_evaluate_resumes_from_its_records_and_every_line_says_what_made_it(tmp_path):
    path = tmp_path / "r.jsonl"
    first = evaluate.evaluate("random", 4, 20, max_moves=30, progress=False, records_path=str(path))
    made_by = lines(path)[0]["made_by"]
    assert made_by == {"agent": "random", "weights_sha256": None, "max_moves": 30, "robot": False, "reality": None,
                       "faults": 0.0, "code": made_by["code"]} and made_by["code"]
    again = evaluate.evaluate("random", 6, 20, max_moves=30, progress=False, records_path=str(path))
    assert sorted(x["seed"] for x in lines(path)) == list(range(20, 26))  # only seeds 24 and 25 played now
    assert without_timing(again) == without_timing(evaluate.evaluate("random", 6, 20, max_moves=30, progress=False))
    fewer = evaluate.evaluate("random", 2, 20, max_moves=30, progress=False, records_path=str(path))
    assert fewer["games"] == 2 and len(lines(path)) == 6 and without_timing(first)["reach"] is not None


def test_dqn_records_carry_the_weights_hash(tmp_path):
    import hashlib

    from baxter2048.policy.network import SHIPPED_WEIGHTS

    path = tmp_path / "r.jsonl"
    evaluate.evaluate("dqn", 1, 0, max_moves=3, progress=False, records_path=str(path))
    assert lines(path)[0]["made_by"]["weights_sha256"] == hashlib.sha256(SHIPPED_WEIGHTS.read_bytes()).hexdigest()


@pytest.mark.parametrize("other, message", [
    ({"max_moves": 20}, "max-moves 30 here, 20 now"),
    ({"agent": "expectimax"}, "agent 'random' here, 'expectimax' now"),
])
def test_records_of_another_run_are_refused(tmp_path, other, message):
    path = tmp_path / "r.jsonl"
    evaluate.evaluate("random", 2, 0, max_moves=30, progress=False, records_path=str(path))
    args = {"agent": "random", "games": 2, "seed": 0, "max_moves": 30, **other}
    with pytest.raises(ValueError, match=f"holds games of another run \\(line 1: {message}\\)"):
        evaluate.evaluate(**args, progress=False, records_path=str(path))
    assert len(lines(path)) == 2


def test_records_of_a_robot_run_are_refused_by_an_engine_run(tmp_path):
    path = tmp_path / "r.jsonl"
    rec = GameRecord(0, "random", 0, 0, 2, {2: 0}, 0.0, robot={}, made_by=RunKey.of("random", -1, True, "ideal")
                     .made_by())
    path.write_text(json.dumps(rec.to_json()) + "\n")
    with pytest.raises(ValueError, match="another run .*robot True here, False now"):
        evaluate.evaluate("random", 2, 0, progress=False, records_path=str(path))


def test_records_without_what_made_them_are_refused(tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_text(json.dumps(GameRecord(0, "random", 4, 2, 4, {2: 0, 4: 1}, 0.0).to_json()) + "\n")
    with pytest.raises(ValueError, match="line 1 does not say what made it"):
        evaluate.evaluate("random", 2, 0, progress=False, records_path=str(path))


def test_a_duplicated_record_counts_once(tmp_path):
    path = tmp_path / "r.jsonl"
    evaluate.evaluate("random", 3, 0, max_moves=10, progress=False, records_path=str(path))
    text = path.read_text()
    path.write_text(text + text.splitlines(keepends=True)[1])
    out = evaluate.evaluate("random", 3, 0, max_moves=10, progress=False, records_path=str(path))
    assert out["games"] == 3 and sum(out["max_tile_hist"].values()) == 3 and len(lines(path)) == 4


def test_a_torn_last_line_is_reported_dropped_and_its_game_played_again(tmp_path, capsys):
    path = tmp_path / "r.jsonl"
    evaluate.evaluate("random", 2, 0, max_moves=10, progress=False, records_path=str(path))
    path.write_text(path.read_text() + '{"seed": 2, "agent": "ran')
    out = evaluate.evaluate("random", 3, 0, max_moves=10, progress=False, records_path=str(path))
    assert f"records {path}: line 3 is torn" in capsys.readouterr().err
    assert out["complete"] and out["games"] == 3 and sorted(x["seed"] for x in lines(path)) == [0, 1, 2]


def test_a_garbage_line_before_the_last_is_an_error_naming_it(tmp_path):
    path = tmp_path / "r.jsonl"
    evaluate.evaluate("random", 2, 0, max_moves=10, progress=False, records_path=str(path))
    first, second = path.read_text().splitlines(keepends=True)
    path.write_text(first + "not json\n" + second)
    with pytest.raises(ValueError, match="line 2 is not a game record"):
        evaluate.evaluate("random", 2, 0, max_moves=10, progress=False, records_path=str(path))


@pytest.mark.parametrize("content", [b"garbage\n", b"\x80\x02}q\x00(X\x06\x00\x00\x00format", b"hello"])
def test_a_file_that_is_not_records_is_refused_and_left_as_it_is(tmp_path, content):
    path = tmp_path / "weights.pt"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="weights.pt: line 1 is not a game record"):
        evaluate.evaluate("random", 2, 0, progress=False, records_path=str(path))
    assert path.read_bytes() == content


def test_a_last_line_without_its_newline_is_kept_and_the_next_starts_clean(tmp_path):
    path = tmp_path / "r.jsonl"
    evaluate.evaluate("random", 2, 0, max_moves=10, progress=False, records_path=str(path))
    path.write_text(path.read_text().rstrip("\n"))
    evaluate.evaluate("random", 3, 0, max_moves=10, progress=False, records_path=str(path))
    assert [x["seed"] for x in lines(path)] == [0, 1, 2]


def test_ctrl_c_during_evaluate_keeps_the_games_and_writes_the_json_marked(tmp_path, capsys, monkeypatch):
    real = engine.play_one

    def interrupted_at_seed_3(agent, seed, max_moves=-1):
        if seed == 3:
            raise KeyboardInterrupt
        return real(agent, seed, max_moves)

    monkeypatch.setattr(engine, "play_one", interrupted_at_seed_3)
    out, records = tmp_path / "r.json", tmp_path / "r.jsonl"
    code, _ = run_cli(capsys, "evaluate", "--agent", "expectimax", "--games", "5", "--seed", "0", "--max-moves",
                      "5", "--workers", "1", "--quiet", "--json", str(out), "--records", str(records))
    r = json.loads(out.read_text())
    assert code == 130 and r["interrupted"] and not r["complete"] and r["missing_seeds"] == [3, 4]
    assert r["games"] == 3 and [x["seed"] for x in lines(records)] == [0, 1, 2]


def test_a_game_that_raises_in_a_worker_stops_the_run_naming_its_seed(tmp_path, capsys, monkeypatch):
    real = engine.play_one

    def broken(agent, seed, max_moves=-1):
        if seed == 4:
            raise RuntimeError("the agent broke")
        return real(agent, seed, max_moves)

    monkeypatch.setattr(engine, "play_one", broken)
    with pytest.raises(executor.GameError, match="in game seed 4: RuntimeError: the agent broke"):
        evaluate.evaluate("random", 8, 0, workers=2, progress=False)
    out = tmp_path / "r.json"
    code, err = run_cli(capsys, "evaluate", "--games", "8", "--seed", "0", "--workers", "2", "--quiet",
                        "--json", str(out))
    r = json.loads(out.read_text())
    assert code == 1 and "in game seed 4: RuntimeError: the agent broke" in err
    assert not r["complete"] and 4 in r["missing_seeds"] and "seed 4" in r["error"]


def _dies(seed):
    os.kill(os.getpid(), signal.SIGKILL)


def _dying_factory():
    return _dies


def _broken_factory():
    raise OSError("no such device")


def test_a_worker_that_cannot_start_is_an_error_not_a_hang():
    with pytest.raises(executor.GameError, match="while starting a worker: OSError: no such device"):
        executor.run_games(_broken_factory, [1, 2, 3], workers=2)


def test_a_seed_that_kills_every_worker_is_given_up_and_named(capsys):
    out = executor.run_games(_dying_factory, [7], workers=2, max_retries=2)
    assert out.missing == [7] and out.results == {} and out.lost_workers == 3 and not out.complete
    assert "given up after 2 retries: 7" in capsys.readouterr().err


# --- kill -9 of a worker mid evaluate ------------------------------------------------------------
def test_a_worker_killed_mid_evaluate_costs_nothing(tmp_path, capsys, monkeypatch):
    """The engine's games: the worker playing seed 13 is killed once (SIGKILL); its games are played
    again on a fresh worker, every seed is recorded once and the figures are an uninterrupted run's."""
    marker, real = tmp_path / "killed", engine.play_one

    def killed_once_at_seed_13(agent, seed, max_moves=-1):
        if seed == 13 and not marker.exists():
            marker.touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return real(agent, seed, max_moves)

    monkeypatch.setattr(engine, "play_one", killed_once_at_seed_13)
    out, records = tmp_path / "r.json", tmp_path / "r.jsonl"
    code, err = run_cli(capsys, "evaluate", "--agent", "random", "--games", "64", "--seed", "10", "--workers", "2",
                        "--quiet", "--json", str(out), "--records", str(records))
    monkeypatch.undo()
    r = json.loads(out.read_text())
    assert code == 0 and marker.exists() and "died (signal SIGKILL)" in err and r["lost_workers"] == 1
    assert sorted(x["seed"] for x in lines(records)) == list(range(10, 74))
    assert r["complete"] and without_timing(r) == without_timing(evaluate.evaluate("random", 64, 10, 1,
                                                                                   progress=False))


def test_a_seed_given_up_leaves_an_incomplete_json_and_a_rerun_completes_it(tmp_path, capsys, monkeypatch):
    real = engine.play_one

    def seed_5_kills_its_worker(agent, seed, max_moves=-1):
        if seed == 5:
            os.kill(os.getpid(), signal.SIGKILL)
        return real(agent, seed, max_moves)

    monkeypatch.setattr(engine, "play_one", seed_5_kills_its_worker)
    out, records = tmp_path / "r.json", tmp_path / "r.jsonl"
    argv = ["evaluate", "--agent", "random", "--games", "8", "--seed", "0", "--workers", "2", "--quiet",
            "--json", str(out), "--records", str(records)]
    code, err = run_cli(capsys, *argv)
    r = json.loads(out.read_text())
    assert code == 1 and not r["complete"] and r["missing_seeds"] == [5] and r["games"] == 7
    assert "never came back from their workers: seeds 5" in err
    monkeypatch.undo()
    code, _ = run_cli(capsys, *argv)
    r = json.loads(out.read_text())
    assert code == 0 and r["complete"] and sorted(x["seed"] for x in lines(records)) == list(range(8))


@limit(240)
def test_a_robot_worker_killed_mid_evaluate_costs_nothing(tmp_path):
    """Robot games: the worker that finished the first game is killed (SIGKILL) half a second into its
    next one; that game is played again, every seed is recorded once and the figures are those of an
    uninterrupted run."""
    from baxter2048.evaluate import robot

    records, killed, done = tmp_path / "r.jsonl", [], threading.Event()

    def kill_a_worker_in_its_second_game():
        while not done.is_set():
            if records.exists() and (finished := lines(records)):
                pid = finished[0]["robot"]["worker"]["pid"]
                time.sleep(0.5)
                if sum(x["robot"]["worker"]["pid"] == pid for x in lines(records)) == 1:
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_a_worker_in_its_second_game, daemon=True)
    killer.start()
    try:
        out = robot.evaluate("random", 3, 5, workers=2, max_moves=2, progress=False, records_path=str(records))
    finally:
        done.set()
        killer.join()
    assert killed and out["lost_workers"] == 1 and out["complete"]
    assert sorted(x["seed"] for x in lines(records)) == [5, 6, 7]
    assert [x["robot"]["worker"]["pid"] for x in lines(records)].count(killed[0]) == 1
    whole = robot.evaluate("random", 3, 5, workers=2, max_moves=2, progress=False)
    for k in ("difference_pp", "misreads_applied", "unsafe_touches", "failures", "retries", "captures_per_move",
              "localization", "complete", "missing_seeds"):
        assert out[k] == whole[k], k
    for side in ("simulator", "robot"):
        assert without_timing(out[side]) == without_timing(whole[side])


# --- play ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, message", [
    (["--video", "{tmp}/game.txt"], "--video {tmp}/game.txt: the file name must end with .mp4 or .gif"),
    (["--video", "{tmp}/game"], "the file name must end with .mp4 or .gif"),
    (["--video", "{tmp}/dir.mp4"], "--video {tmp}/dir.mp4 is a directory"),
    (["--video", "{tmp}/missing/game.gif"], "the directory {tmp}/missing does not exist"),
    (["--json", "{tmp}/missing/game.json"], "--json {tmp}/missing/game.json: the directory {tmp}/missing does not"),
    (["--json", "{tmp}"], "is a directory; give a file name"),
    (["--json", "{tmp}/game.gif", "--video", "{tmp}/game.gif"], "--json and --video are the same file"),
    (["--faults", "2"], "--faults: must be a rate between 0 and 1, got 2"),
    (["--max-moves", "-5"], "--max-moves: must be at least -1"),
    (["--seed", "-3"], "--seed: must be at least 0, got -3"),
    (["--terminal", "--video", "{tmp}/game.mp4"], "--video is for the robot's game, not --terminal"),
    (["--terminal", "--faults", "0.2"], "--faults is for the robot's game, not --terminal"),
    (["--terminal", "--delay", "-1"], "--delay: must be 0 seconds or more, got -1"),
    (["--agent", "clever"], "unknown agent 'clever'"),
    (["--agent", "dqn:{tmp}/none.pt"], "DQN weights file not found"),
])
def test_play_refuses_a_bad_option_before_the_game(capsys, tmp_path, monkeypatch, argv, message):
    (tmp_path / "dir.mp4").mkdir()
    import baxter2048.play as play

    monkeypatch.setattr(play, "play_robot", lambda *a, **k: pytest.fail("the robot's game started"))
    monkeypatch.setattr(play, "play_terminal", lambda *a, **k: pytest.fail("the terminal game started"))
    code, err = run_cli(capsys, "play", *[a.format(tmp=tmp_path) for a in argv])
    assert code == 2 and message.format(tmp=tmp_path) in err and "Traceback" not in err


def test_ctrl_c_during_a_terminal_game_writes_its_record_marked(tmp_path, capsys, monkeypatch):
    pauses = []

    def pause(s):
        pauses.append(s)
        if len(pauses) == 4:
            raise KeyboardInterrupt

    monkeypatch.setattr(time, "sleep", pause)
    out = tmp_path / "game.json"
    code, _ = run_cli(capsys, "play", "--terminal", "--agent", "random", "--delay", "0.5", "--json", str(out))
    r = json.loads(out.read_text())
    assert code == 130 and r["interrupted"] is True and r["moves_applied"] == 4


def test_ctrl_c_during_a_robot_game_writes_its_record_marked(tmp_path, capsys, monkeypatch):
    from baxter2048 import robot

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(robot, "play_game", interrupted)
    out = tmp_path / "game.json"
    code, _ = run_cli(capsys, "play", "--agent", "random", "--seed", "4", "--reality", "nominal", "--json", str(out))
    r = json.loads(out.read_text())
    assert code == 130 and r["interrupted"] is True and r["seed"] == 4 and r["reality"] == {"level": "nominal",
                                                                                           "seed": 4}


def test_ctrl_c_during_a_robot_game_writes_the_report_so_far_where_the_robot_attaches_it(tmp_path, capsys,
                                                                                          monkeypatch):
    from baxter2048 import robot

    def interrupted(*a, **k):
        exc = KeyboardInterrupt()
        exc.report = robot.GameReport(seed=4, agent="random", max_tile=8, score=20, moves_applied=3)
        raise exc

    monkeypatch.setattr(robot, "play_game", interrupted)
    out = tmp_path / "game.json"
    code, _ = run_cli(capsys, "play", "--agent", "random", "--seed", "4", "--json", str(out))
    r = json.loads(out.read_text())
    assert code == 130 and r["interrupted"] is True and (r["moves_applied"], r["max_tile"]) == (3, 8)


# --- weights -------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["evaluate", "play"])
def test_dqn_weights_that_are_not_finite_are_refused_before_any_game(tmp_path, capsys, monkeypatch, command):
    from baxter2048.policy import network

    net, obj = network.network_from_file(network.SHIPPED_WEIGHTS)
    with torch.no_grad():
        next(net.parameters()).fill_(float("nan"))
    path = tmp_path / "nan.pt"
    network.save_weights(path, net, obj.get("meta", {}))
    played = []
    monkeypatch.setattr(executor, "run_games", lambda *a, **k: played.append(1))
    import baxter2048.play as play

    monkeypatch.setattr(play, "play_robot", lambda *a, **k: played.append(1))
    code, err = run_cli(capsys, command, "--agent", f"dqn:{path}", "--max-moves", "2")
    assert code == 2 and f"{path}: the DQN network's layers.0.weight holds values that are not finite" in err
    assert not played


@pytest.mark.parametrize("command", ["evaluate", "play"])
@pytest.mark.parametrize("content", [b"\x00not weights", "pickle"])
def test_dqn_weights_that_are_not_weights_get_our_message_not_torchs(tmp_path, capsys, command, content):
    path = tmp_path / "w.pt"
    if content == "pickle":
        torch.save({"x": _NotWeights()}, path)
    else:
        path.write_bytes(content)
    code, err = run_cli(capsys, command, "--agent", f"dqn:{path}", "--max-moves", "2")
    assert code == 2 and f"cannot read DQN weights {path}: the file is damaged or not a baxter2048 weights" in err
    assert "weights_only" not in err


def _digits_checkpoint(tmp_path, change):
    from baxter2048.vision import tile_model

    path = tmp_path / "digits.pt"
    tile_model.save_checkpoint(tile_model.TileMLP(hidden=8), path, {})
    payload = torch.load(path, weights_only=True)
    change(payload)
    torch.save(payload, path)
    return path


def _nan_hidden(p):
    p["state_dict"]["hidden.weight"].fill_(float("nan"))


def _inf_out(p):
    p["state_dict"]["out.bias"][3] = float("inf")


def _wrong_shape(p):
    p["state_dict"]["out.weight"] = torch.zeros(17, 9, dtype=torch.float16)


def _missing_bias(p):
    del p["state_dict"]["out.bias"]


def _bad_hidden(p):
    p["hidden"] = -3


def _bad_meta(p):
    p["meta"] = "{not json"


@pytest.mark.parametrize("change, message", [
    (_nan_hidden, "its hidden.weight holds values that are not finite"),
    (_inf_out, "its out.bias holds values that are not finite"),
    (_wrong_shape, "its out.weight has shape (17, 9), the network needs (17, 8)"),
    (_missing_bias, "its weights are not those of the network it describes"),
    (_bad_hidden, "its hidden layer size -3 is not a positive whole number"),
    (_bad_meta, "its meta is not JSON"),
])
def test_a_digits_checkpoint_is_checked_on_load(tmp_path, change, message):
    from baxter2048.vision import tile_model

    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        tile_model.load_model(_digits_checkpoint(tmp_path, change))


class _NotWeights:  # a pickle torch's safe loader refuses
    pass


@pytest.mark.parametrize("content", [b"not a checkpoint", "pickle"])
def test_a_file_that_is_not_weights_gets_our_message_not_torchs(tmp_path, content):
    from baxter2048.policy import checkpoint
    from baxter2048.vision import tile_model

    path = tmp_path / "w.pt"
    if content == "pickle":
        torch.save({"x": _NotWeights()}, path)
    else:
        path.write_bytes(content)
    for load, message in ((tile_model.load_model, "is corrupt or not a checkpoint"),
                          (checkpoint.read, "the file is damaged or not a baxter2048 checkpoint")):
        with pytest.raises(ValueError) as exc:
            load(path)
        assert message in str(exc.value) and "weights_only" not in str(exc.value)
        assert exc.value.__cause__ is None and exc.value.__suppress_context__


def _training_checkpoint(tmp_path):
    from baxter2048.policy.network import CHECKPOINT_FORMAT, QNetwork

    net = QNetwork(hidden=(4,))
    state = {"format": CHECKPOINT_FORMAT, "version": 1, "config": {}, "architecture": net.architecture(),
             "online": net.state_dict(), "target": net.state_dict(), "optimizer": {}, "memory": {}, "rng": {},
             "step": 0, "learning_iterations": 0, "log": "[]", "best_rate": 0.0, "wall_s": 0.0}
    return state


@pytest.mark.parametrize("change, message", [
    (lambda s: s["online"]["layers.0.weight"].fill_(float("nan")),
     "its online network's layers.0.weight holds values that are not finite"),
    (lambda s: s["target"].update({"layers.0.bias": torch.zeros(5)}),
     "its target network's layers.0.bias has shape (5,)"),
    (lambda s: s.pop("memory"), "lacks memory"),
    (lambda s: s.update(format="baxter2048-dqn-weights"), "holds weights only"),
    (lambda s: s.update(format="someone-else"), "is not a baxter2048 training checkpoint"),
    (lambda s: s.update(architecture={"history": "two"}), "is not one of a Q-network"),
])
def test_a_training_checkpoint_is_checked_before_a_resume(tmp_path, change, message):
    from baxter2048.policy import checkpoint

    state = _training_checkpoint(tmp_path)
    keys = list(state["online"])
    assert "layers.0.weight" in keys or pytest.fail(f"the network's names changed: {keys}")
    change(state)
    path = tmp_path / "checkpoint.pt"
    torch.save(state, path)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        checkpoint.read(path)
    with pytest.raises(FileNotFoundError, match="training checkpoint not found"):
        checkpoint.read(tmp_path / "none.pt")


def test_records_read_back_equal_what_was_written(tmp_path):
    path = tmp_path / "r.jsonl"
    evaluate.evaluate("random", 2, 0, max_moves=5, progress=False, records_path=str(path))
    for r in read_records(str(path)):
        assert GameRecord.from_json(r.to_json()) == r and r.made_by["max_moves"] == 5
