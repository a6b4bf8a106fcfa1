"""The app on the phone: tiles slide, the new tile appears, merged tiles pop, banners come and go;
settled, it shows exactly what the display draws."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import app, display, game, reality


def random_boards(n, seed=0):
    rng = np.random.default_rng(seed)
    for i in range(n):
        g = game.Game(seed=i)
        for _ in range(int(rng.integers(0, 300))):
            if g.over:
                break
            g.step(int(rng.choice(g.legal_actions())))
        yield g.board


def moved(seed=1, action=None):
    """(before, action, game after) of one move of a seeded game."""
    g = game.Game(seed=seed)
    before = g.board
    a = g.legal_actions()[0] if action is None else action
    g.step(a)
    return before, a, g


def test_tile_motions_land_where_the_game_slides_them():
    for board in random_boards(400):
        for a in range(4):
            motions = app.tile_motions(board, a)
            landed = np.zeros((4, 4), np.int64)
            for (r0, c0), to, v, _ in motions:
                assert board[r0, c0] == v
                landed[to] += v
            assert np.array_equal(landed, game.slide(board, a)[0])
            merged = [to for _, to, _, merges in motions if merges]
            assert all(merged.count(to) == 2 for to in merged), "a merge is one pair"


def test_a_merge_pairs_the_tiles_nearest_the_wall():
    motions = app.tile_motions(np.array([[2, 2, 2, 0]] + [[0] * 4] * 3), "left")
    assert motions == [((0, 0), (0, 0), 2, True), ((0, 1), (0, 0), 2, True), ((0, 2), (0, 1), 2, False)]


def test_the_instant_app_shows_the_displays_drawing():
    a = app.PhoneApp.from_reality(None)
    before, action, g = moved()
    a.move(1.0, before, action, g.board, g.score, g.over)
    assert a.settled(1.0) and a.picture_key(1.0) == a.picture_key(50.0)
    assert np.array_equal(a.draw(1.0), display.draw_game(g))
    ideal = app.PhoneApp.from_reality(reality.Reality.sample("ideal", 3))
    for i in range(200):  # no banner, ever
        ideal.move(float(i), before, action, g.board, g.score, g.over)
    assert ideal.banners == []


def test_a_move_slides_then_pops_then_settles():
    a = app.PhoneApp(slide_ms=100, pop_ms=200)
    before, action, g = moved(seed=4)
    a.show(before, 0, False)
    a.move(2.0, before, action, g.board, g.score, g.over)
    settled = display.draw_game(g)
    pictures = {t: a.draw(t) for t in (2.0, 2.05, 2.12, 2.2, 2.29, 2.31)}
    keys = {t: a.picture_key(t) for t in pictures}
    assert len({keys[t] for t in (2.0, 2.05, 2.12, 2.2, 2.29)}) == 5 and keys[2.31][1] is None
    for t in (2.0, 2.05, 2.12, 2.2):  # (at 2.29 the ease has all but ended: the same pixels)
        assert not np.array_equal(pictures[t], settled), t
    assert np.array_equal(pictures[2.31], settled)
    assert a.picture_key(2.056) == a.picture_key(2.055), "one picture per frame of the phone's refresh"
    # Mid-slide the moving tiles are between cells: the picture is neither the old board nor the new one.
    old = display.draw(before, 0)
    assert not np.array_equal(pictures[2.05], old)
    # In the pop the new tile grows: the board but for its cell is the settled one.
    slid = game.slide(before, action)[0]
    r, c = np.argwhere((slid == 0) & (g.board != 0))[0]
    x0, y0, x1, y1 = (int(v) for v in display.LAYOUT.cell_px(r, c))
    bx0, by0, bx1, by1 = (int(v) for v in display.LAYOUT.board_px)
    diff = np.any(pictures[2.2] != settled, axis=2)
    if not any(m for _, _, _, m in app.tile_motions(before, action)):
        assert diff[y0:y1, x0:x1].any() and not diff[:y0].any()
    assert not diff[:by0].any() and not diff[by1:].any(), "the heading and the page are settled"


def test_merged_tiles_pop_above_their_size():
    a = app.PhoneApp(slide_ms=100, pop_ms=200)
    before = np.array([[2, 2, 0, 0]] + [[0] * 4] * 3)
    after = np.array([[4, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 2]])
    a.move(0.0, before, "left", after, 4, False)
    x0, y0, x1, y1 = (int(v) for v in display.LAYOUT.cell_px(0, 0))
    settled = display.draw(after, 4)
    mid = a.draw(0.1 + 0.1)  # the pop's peak, scale 1.2: the tile spills into the gap around its cell
    gap = display.LAYOUT.gap * display.LAYOUT.pixel_ratio
    ring = (slice(y0 + 10, y1 - 10), slice(x1, x1 + int(gap) - 2))
    assert not np.array_equal(mid[ring], settled[ring])


def test_banners_are_drawn_from_the_realitys_stream():
    r = reality.Reality("hard", 7, {**reality.Reality.sample("hard", 7).to_json(),
                                    "app": {"slide_ms": 0.0, "pop_ms": 0.0, "overlay_prob": 0.3,
                                            "overlay_min_s": 1.0, "overlay_max_s": 3.0}})
    before, action, g = moved()
    runs = []
    for _ in range(2):
        a = app.PhoneApp.from_reality(r)
        for i in range(100):
            a.move(10.0 * i, before, action, g.board, g.score, g.over)
        runs.append(a.banners)
    assert runs[0] == runs[1] and 15 <= len(runs[0]) <= 45
    assert all(1.0 <= t1 - t0 <= 3.0 for t0, t1 in runs[0])
    t0, t1 = runs[0][0]
    a = app.PhoneApp.from_reality(r)
    a.move(t0, before, action, g.board, g.score, g.over)
    a.banners = runs[0][:1]
    covered = a.draw((t0 + t1) / 2)
    h = covered.shape[0]
    assert a.banner_on((t0 + t1) / 2) and not a.banner_on(t1)
    assert not np.array_equal(covered[: h // 3], display.draw_game(g)[: h // 3])
    assert np.array_equal(covered[h // 3 + 1:], display.draw_game(g)[h // 3 + 1:])


def test_bad_timing_is_refused():
    with pytest.raises(ValueError, match="app timing"):
        app.PhoneApp(slide_ms=-1)
    with pytest.raises(ValueError, match="app timing"):
        app.PhoneApp(overlay_min_s=3, overlay_max_s=1)


def test_settle_ends_the_animation_and_the_banners():
    a = app.PhoneApp(slide_ms=100, pop_ms=200, overlay_prob=1.0)
    before, action, g = moved()
    a.move(5.0, before, action, g.board, g.score, g.over)
    assert not a.settled(5.1) and a.banner_on(5.1)
    a.settle()
    assert a.settled(0.0) and not a.banner_on(5.1)
    assert np.array_equal(a.draw(0.0), display.draw_game(g))


def test_a_frozen_app_shows_the_freezes_first_picture_until_it_ends():
    a = app.PhoneApp(slide_ms=100, pop_ms=200)
    before, action, g = moved()
    a.move(5.0, before, action, g.board, g.score, g.over)
    mid = a.draw(5.05)  # halfway through the slide
    a.freeze(5.05, 5.6)
    assert a.frozen(5.05) and a.frozen(5.59) and not a.frozen(5.6) and not a.frozen(5.0)
    for t in (5.1, 5.3, 5.55):  # the slide and the pop go on underneath; the screen does not
        assert a.picture_key(t) == a.picture_key(5.05)
        assert np.array_equal(a.draw(t), mid)
    assert np.array_equal(a.draw(5.6), display.draw_game(g))  # thawed: settled by then
    with pytest.raises(ValueError, match="end after"):
        a.freeze(2.0, 1.0)
    a.settle()
    assert not a.frozen(5.3)
