import json
import subprocess
import sys

import pytest
from baxter2048 import cli, evaluate, stats
from baxter2048.evaluate.records import GameRecord, read_records


def test_evaluate_json_has_the_documented_fields(tmp_path):
    out = tmp_path / "r.json"
    assert cli.main(["evaluate", "--agent", "random", "--games", "300", "--seed", "7", "--workers", "2",
                     "--json", str(out), "--quiet"]) == 0
    r = json.loads(out.read_text())
    for key in ("agent", "games", "seed", "reach", "reach_ci95", "moves_to_reach", "moves_per_game",
                "mean_score", "max_tile_hist", "seconds_per_move"):
        assert key in r
    assert r["games"] == 300 and r["seed"] == 7 and r["agent"] == "random"
    for k in ("128", "256", "512", "2048", "4096", "8192"):
        lo, hi = r["reach_ci95"][k]
        assert 0 <= lo <= r["reach"][k] <= hi <= 1
    assert 0.45 < r["reach"]["128"] < 0.65  # random play: ~55.5 %
    assert 80 < r["moves_to_reach"]["128"] < 105  # ~92
    assert sum(r["max_tile_hist"].values()) == 300


def test_evaluate_is_reproducible_and_game_i_uses_seed_plus_i():
    a = evaluate.evaluate("random", 20, 100, workers=1, progress=False)
    b = evaluate.evaluate("random", 20, 100, workers=2, progress=False)
    assert a == {**b, "seconds_per_move": a["seconds_per_move"]}
    from baxter2048 import game

    single = game.play_random_game(105)
    c = evaluate.evaluate("random", 1, 105, workers=1, progress=False)
    assert c["moves_per_game"] == single["moves"]


def test_evaluate_expectimax_runs_through_the_cli():
    r = evaluate.evaluate("expectimax", 2, 0, workers=1, max_moves=60, progress=False)
    assert r["moves_per_game"] == 60 and r["seconds_per_move"] > 0


def test_evaluate_dqn_with_a_weights_path_equals_the_shipped_agent(tmp_path):
    from baxter2048.policy import network as dqn

    shipped = evaluate.evaluate("dqn", 3, 11, workers=1, max_moves=80, progress=False)
    named = evaluate.evaluate(f"dqn:{dqn.SHIPPED_WEIGHTS}", 3, 11, workers=1, max_moves=80, progress=False)
    assert {**named, "agent": "dqn", "seconds_per_move": 0} == {**shipped, "seconds_per_move": 0}
    with pytest.raises(Exception, match="nowhere.pt"):
        evaluate.evaluate(f"dqn:{tmp_path / 'nowhere.pt'}", 1, 0, workers=1, progress=False)


def test_records_file_holds_every_game_and_gives_back_the_same_summary(tmp_path):
    path = tmp_path / "games.jsonl"
    s = evaluate.evaluate("expectimax", 3, 40, workers=1, max_moves=30, progress=False, records_path=str(path))
    records = read_records(str(path))
    assert sorted(r.seed for r in records) == [40, 41, 42]
    assert all(r.agent == "expectimax" and r.moves == 30 and r.robot is None for r in records)
    assert all(GameRecord.from_json(r.to_json()) == r for r in records)
    again = stats.summarize("expectimax", 40, [r.to_json() for r in sorted(records, key=lambda r: r.seed)])
    assert {**again, "complete": True, "missing_seeds": [], "lost_workers": 0} == s


def test_wilson_interval():
    lo, hi = stats.wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-3) and hi == pytest.approx(0.5962, abs=1e-3)


def test_cli_help_and_unknown_agent():
    out = subprocess.run([sys.executable, "-m", "baxter2048.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "evaluate" in out.stdout and "play" in out.stdout
    with pytest.raises(ValueError, match="unknown agent"):
        evaluate.evaluate("clever", 1, 0, progress=False)


def test_play_terminal_draws_every_move(capsys):
    from baxter2048.play import play_terminal

    rec = play_terminal("expectimax", seed=3, max_moves=5)
    text = capsys.readouterr().out
    assert rec["moves_applied"] == 5 and text.count("move ") == 5 and "+-----" in text


def test_evaluate_robot_at_nominal_records_the_level_and_each_games_localization(tmp_path):
    out = tmp_path / "robot.json"
    assert cli.main(["evaluate", "--robot", "--reality", "nominal", "--agent", "expectimax", "--games", "1",
                     "--seed", "3", "--max-moves", "3", "--workers", "1", "--quiet", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["reality"] == "nominal" and r["failures"] == [] and r["misreads_applied"] == 0
    (game_loc,) = r["localization"]["games"]
    assert game_loc["seed"] == 3 and game_loc["position_error_mm"] < 1.0 and game_loc["true_offset_mm"] > 0
    assert r["captures_per_move"] >= 1.0
