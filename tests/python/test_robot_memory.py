"""evaluate --robot's per-worker memory figures: RSS after each game, growth after the first."""

import pytest
from baxter2048 import robot


def test_rss_is_read_from_proc_and_plausible():
    mb = robot._rss_mb()
    assert 10 < mb < 20_000


def test_rss_growth_is_per_worker_from_its_first_game_to_its_last():
    recs = [
        {"seed": 1, "worker": {"pid": 7, "game_index": 2, "rss_mb": 110.0}},
        {"seed": 0, "worker": {"pid": 7, "game_index": 1, "rss_mb": 100.0}},
        {"seed": 2, "worker": {"pid": 9, "game_index": 1, "rss_mb": 200.0}},
        {"seed": 3, "worker": {"pid": 7, "game_index": 3, "rss_mb": 105.0}},
        {"seed": 4},  # an old record without the field is ignored
    ]
    g = robot.rss_growth(recs)
    assert set(g) == {"7", "9"}
    assert g["7"]["games"] == 3
    assert g["7"]["rss_first_mb"] == 100.0 and g["7"]["rss_last_mb"] == 105.0
    assert g["7"]["rss_max_mb"] == 110.0
    assert g["7"]["growth"] == pytest.approx(0.05)
    assert g["9"]["growth"] == 0.0
