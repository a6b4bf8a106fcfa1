"""evaluate --robot's per-worker memory figures: RSS after each game, growth after the first."""

import pytest
from baxter2048.evaluate import robot


def test_rss_is_read_from_proc_and_plausible():
    mb = robot.rss_mb()
    assert 10 < mb < 20_000


def test_rss_growth_is_per_worker_from_its_first_game_to_its_last():
    samples = [
        {"pid": 7, "game_index": 2, "rss_mb": 110.0},
        {"pid": 7, "game_index": 1, "rss_mb": 100.0},
        {"pid": 9, "game_index": 1, "rss_mb": 200.0},
        {"pid": 7, "game_index": 3, "rss_mb": 105.0},
    ]
    g = robot.rss_growth(samples)
    assert set(g) == {"7", "9"}
    assert g["7"]["games"] == 3
    assert g["7"]["rss_first_mb"] == 100.0 and g["7"]["rss_last_mb"] == 105.0
    assert g["7"]["rss_max_mb"] == 110.0
    assert g["7"]["growth"] == pytest.approx(0.05)
    assert g["9"]["growth"] == 0.0


def test_a_robot_games_record_has_the_games_figures_and_the_robots_own():
    import json

    from baxter2048.evaluate.records import GameRecord
    from baxter2048.robot import GameReport, MoveRecord

    rep = GameReport(seed=5, agent="dqn", max_tile=64, score=500, moves_applied=2, misreads_applied=1,
                     first_reach={"2": 1, "4": 1, "64": 2})
    rep.moves.append(MoveRecord(true_board=[[0] * 4] * 4, read_board=[[0] * 4] * 4, action=0, registered="up",
                                peak_force_n=1.0, solve_s=0.0))
    rep.time_split_s["policy"] = 0.25
    r = robot.record_of(rep)
    assert (r.seed, r.agent, r.moves, r.max_tile, r.score, r.decision_s) == (5, "dqn", 2, 64, 500, 0.25)
    assert r.first_reach == {2: 1, 4: 1, 64: 2}
    assert r.robot["misreads_applied"] == 1 and r.robot["retries"] == {"capture": 0, "swipe": 0}
    assert "moves" not in r.robot and "score" not in r.robot  # per-move records stay in play --json
    assert GameRecord.from_json(json.loads(json.dumps(r.to_json()))) == r
