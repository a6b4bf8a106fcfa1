"""The screen's fast paths give the pictures of the straightforward ones, pixel for pixel: the texture
uploaded by its changed rectangles (cpp/sim/gl_screen_texture.h) against mjr_uploadTexture of the whole
texture (BAXTER2048_SCREEN_UPLOAD=full), the app's pictures put together from cached parts against
display.draw, the banner from its cached patch against drawing it, the brightness table through cv2."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import app, display, game, placement, reality, sim

VIEWS = ((sim.HAND_CAMERA, 640, 400), (sim.OVERVIEW_CAMERA, 320, 240), ("phone_top", 400, 300))


def _world(monkeypatch, upload: str, **kw) -> sim.World:
    monkeypatch.setenv("BAXTER2048_SCREEN_UPLOAD", upload)
    w = sim.World(**kw)
    w.set_qpos(sim.VIEWING_Q)
    w.hand_image()  # the first render reads the setting
    if upload == "full" or w.render_backend == "osmesa":  # llvmpipe's mipmaps are the CPU's halving
        assert w.core.screen_upload == upload
    return w


def _frames(w: sim.World) -> list[np.ndarray]:
    return [w.core.render(cam, width, height) for cam, width, height in VIEWS]


def _same_frames(worlds, picture=None) -> bool:
    shots = []
    for w in worlds:
        if picture is not None:
            w.set_screen(picture)
        shots.append(_frames(w))
    return all(np.array_equal(a, b) for a, b in zip(*shots))


def _games(seed: int, moves: int):
    return game.random_moves(game.Game(seed=seed), seed, moves)


# ------------------------------------------------------------------------ the texture upload
def test_changed_rectangles_upload_to_the_texture_a_full_upload_makes(monkeypatch):
    worlds = [_world(monkeypatch, "full"), _world(monkeypatch, "partial")]
    assert _same_frames(worlds)
    # A game move by move: a few cells and the score change at a time.
    for g in _games(seed=2, moves=25):
        assert _same_frames(worlds, display.draw_game(g))
    # Single texels at odd places, the corners included; then a picture of noise (every texel changes).
    rng = np.random.default_rng(0)
    pic = display.draw_game(g)
    for x, y in ((0, 0), (639, 1379), (1, 3), (333, 777), (638, 2), (5, 1378)):
        pic = pic.copy()
        pic[y, x] = rng.integers(0, 256, 3)
        assert _same_frames(worlds, pic)
    assert _same_frames(worlds, rng.integers(0, 256, pic.shape, dtype=np.uint8))
    assert _same_frames(worlds, display.draw(g.board, g.score, over=True))  # the game-over overlay
    assert _same_frames(worlds, pic)


def test_many_changes_between_renders_are_all_uploaded(monkeypatch):
    worlds = [_world(monkeypatch, "full"), _world(monkeypatch, "partial")]
    rng = np.random.default_rng(1)
    base = display.draw(np.zeros((4, 4), np.int64))
    pics = []
    for _ in range(30):  # thin stripes far apart: many rectangles, more than are kept apart
        p = (pics[-1] if pics else base).copy()
        y = int(rng.integers(0, 1380))
        p[y, int(rng.integers(0, 600)):][:40] = rng.integers(0, 256, 3)
        pics.append(p)
    for w in worlds:
        for p in pics:
            w.set_screen(p)
    assert _same_frames(worlds)
    for w in worlds:  # and back to a picture seen before the last render
        w.set_screen(base)
    assert _same_frames(worlds)


def test_a_game_in_a_nominal_reality_looks_the_same_either_way(monkeypatch):
    """Animations, banners and the screen's brightness: the app's pictures through the world."""
    r = reality.Reality.sample("nominal", seed=5)
    r_app = reality.Reality(r.level, r.seed, {**r.to_json(), "app": {**r.to_json()["app"], "overlay_prob": 0.5}})
    worlds = [_world(monkeypatch, "full", game=game.Game(seed=4), reality=r_app),
              _world(monkeypatch, "partial", game=game.Game(seed=4), reality=r_app)]
    before = [w._lut for w in worlds]
    assert before[0] is not None, "a nominal screen has its brightness"
    rng = np.random.default_rng(3)
    for _ in range(12):
        with worlds[0].referee():
            action = int(rng.choice(worlds[0].game.legal_actions()))
        for w in worlds:
            g = w.game
            b = g.board
            g.step(action)
            w._app.move(w.time, b, action, g.board, g.score, g.over)
            w._pinned = False
        for dt_steps in (0, 8, 30, 60, 200):  # sliding, popping, settled
            for w in worlds:
                w.step(dt_steps)
                w._refresh_screen()
            shots = [(w.core.render(sim.HAND_CAMERA, 640, 400), w.core.render("phone_top", 400, 300)) for w in worlds]
            assert all(np.array_equal(a, b) for a, b in zip(*shots))
    assert worlds[0]._app.banners, "the test saw a banner"


# ------------------------------------------------------------------------ the app's pictures
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cached_drawing_is_draw_pixel_for_pixel(seed):
    for g in _games(seed, moves=400):
        if g.moves % 7 == 0 or g.over:
            assert np.array_equal(display.draw_cached(g.board, g.score, over=g.over),
                                  display.draw(g.board, g.score, over=g.over))
    assert g.over


def test_cached_drawing_of_any_tiles_and_scores():
    rng = np.random.default_rng(7)
    values = [0, 2, 4, 8, 16, 128, 1024, 2048, 4096, 65536, 131072]
    for score in (0, 4, 96, 1234, 99999, 1_234_567, 10**12):
        board = rng.choice(values, size=(4, 4))
        assert np.array_equal(display.draw_cached(board, score), display.draw(board, score))
    assert np.array_equal(display.draw_cached(board, 5, over=True), display.draw(board, 5, over=True))
    # Cells off whole pixels (the wide page's gaps): the tiles come from a drawing of the whole board.
    lay = display.DESKTOP_LAYOUT
    assert not float(lay.cell_px(0, 1)[0]).is_integer()
    assert np.array_equal(display.draw_cached(board, 77, layout=lay), display.draw(board, 77, layout=lay))


def test_the_cached_banner_is_the_drawn_banner():
    a = app.PhoneApp(slide_ms=100, pop_ms=200, overlay_prob=1.0, rng=np.random.default_rng(2))
    rng = np.random.default_rng(4)
    g = game.Game(seed=6)
    for k in range(8):
        before, action = g.board, int(rng.choice(g.legal_actions()))
        g.step(action)
        a.move(float(k), before, action, g.board, g.score, g.over)
        for dt in (0.0, 0.05, 0.15, 0.29, 0.5):
            t = k + dt
            under = (display.draw(g.board, g.score, over=g.over) if a.settled(t)
                     else a._moving(a._move.time + a._frame(t) / app.FRAME_HZ))
            assert a.banner_on(t)
            assert np.array_equal(a.draw(t), app.draw_banner(under))
    assert not np.array_equal(app.draw_banner(under), under)


def test_the_screens_brightness_is_its_table_applied_to_the_picture(monkeypatch):
    """The world looks the table up where the picture changed: the same as uploading lut[picture]."""
    base = reality.Reality.sample("ideal", 0).to_json()
    dim = reality.Reality("nominal", 0, {**base, "light": {**base["light"], "screen_brightness": 0.8}})
    lut = placement.brightness_lut(0.8)
    worlds = [_world(monkeypatch, "partial", reality=dim), _world(monkeypatch, "full")]
    rng = np.random.default_rng(0)
    pics = [rng.integers(0, 256, (1380, 640, 3), dtype=np.uint8)]
    pics += [display.draw_game(g) for g in _games(seed=3, moves=6)]
    pics.append(pics[-1].copy())
    pics[-1][700:705, 100:130] = 7  # a small change
    for pic in pics:
        worlds[0].set_screen(pic)
        worlds[1].set_screen(lut[pic])
        assert _same_frames(worlds)
    with pytest.raises(ValueError, match="256 entries"):
        worlds[0].core.set_screen_texture(pics[0], lut[:10])
