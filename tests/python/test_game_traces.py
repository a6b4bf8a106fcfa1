"""Differential test against moves recorded from the original web game's own logic."""

import gzip
import json

import numpy as np
from baxter2048 import game


def test_every_recorded_move_matches_the_original(data_dir):
    path = data_dir / "original_2048_traces.jsonl.gz"
    records = [json.loads(line) for line in gzip.open(path, "rt")]
    assert len(records) == 24085
    checked = ignored_after_win = 0
    terminated = {}
    for rec in records:
        before = np.array(rec["board_before"])
        if terminated.get(rec["game"]) and not rec["keep_playing"]:
            # The original ignores input once a game is won and the player did not "keep going".
            assert rec["moved"] is False and rec["board_after"] == rec["board_before"]
            ignored_after_win += 1
            continue
        a = game.parse_action(rec["direction"])
        assert a == rec["dir"]
        after, gain = game.slide(before, a)
        moved = not np.array_equal(after, before)
        assert after.tolist() == rec["board_after_slide"], rec
        assert gain == rec["score_gain"], rec
        assert moved == rec["moved"], rec
        # Game-over after a real move, once the new tile is in: no legal move left.
        if rec["moved"]:
            over = len(game.legal_actions(np.array(rec["board_after"]))) == 0
            assert over == rec["over"], rec
            # The bitboard engine agrees with the value engine on every recorded board.
            g = game.Game.from_board(before)
            assert g.step(a) == (True, rec["score_gain"])
            assert game.slide_bits(np.array([game.to_bits(before)], np.uint64), np.array([a]))[0][0] == \
                game.to_bits(after)
        terminated[rec["game"]] = rec["terminated"]
        checked += 1
    assert checked + ignored_after_win == len(records)
    assert ignored_after_win == 2  # the "stop" games 332 and 335 (344 is not in this 116-game file)
