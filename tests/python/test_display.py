"""The phone display: the original web game's colours, fonts and layout at the phone's pixels."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import display, game

L = display.LAYOUT


def hex_rgb(h: str) -> tuple[int, int, int]:
    return tuple(int(h[i:i + 2], 16) for i in (1, 3, 5))


def cell_corner_colour(img, r, c):
    """Colour just inside a cell's corner (the tile's background, clear of its number and rounding)."""
    x0, y0, _, _ = (int(v) for v in L.cell_px(r, c))
    return tuple(int(v) for v in img[y0 + 12, x0 + 12])


BOARD = np.array([[2, 4, 8, 16], [32, 64, 128, 256], [512, 1024, 2048, 4096], [0, 0, 8, 131072]])


def test_size_and_type():
    img = display.draw(BOARD, 1234)
    assert img.shape == (1380, 640, 3) and img.dtype == np.uint8
    assert L.size_px == (640, 1380)
    assert L.board_px == (40, 400, 600, 960)  # 280 CSS px at a pixel ratio of 2


def test_the_original_colours():
    img = display.draw(BOARD, 0)
    for r in range(4):
        for c in range(4):
            v = int(BOARD[r, c])
            want = hex_rgb(display.TILE_COLORS.get(v, display.SUPER_TILE) if v else display.EMPTY_CELL)
            assert cell_corner_colour(img, r, c) == want, (r, c, v)
    # board background between cells, page background outside
    x0, y0, x1, y1 = (int(v) for v in L.board_px)
    assert tuple(img[y0 + 8, (x0 + x1) // 2]) == hex_rgb("#bbada0")
    assert tuple(img[y1 + 20, 5]) == hex_rgb("#faf8ef")


@pytest.mark.parametrize("value, text", [(2, "#776e65"), (4, "#776e65"), (8, "#f9f6f2"), (2048, "#f9f6f2"),
                                         (8192, "#f9f6f2")])
def test_text_colour_is_dark_on_2_and_4_light_otherwise(value, text):
    img = display.draw(np.full((4, 4), value), 0)
    x0, y0, x1, y1 = (int(v) for v in L.cell_px(0, 0))
    cell = img[y0:y1, x0:x1].reshape(-1, 3).astype(int)
    bg = np.array(hex_rgb(display.TILE_COLORS.get(value, display.SUPER_TILE)))
    ink = cell[np.abs(cell - bg).sum(1) > 60]  # pixels of the number
    assert len(ink) > 50
    # the most distinct ink pixels are the text colour itself (anti-aliasing blends towards the tile)
    far = ink[np.argsort(-np.abs(ink - bg).sum(1))[:20]]
    assert np.abs(far.mean(0) - hex_rgb(text)).max() < 12


def test_font_shrinks_with_digits():
    sizes = [display.tile_font_css(v, L.cell_size) for v in (2, 64, 128, 1024, 16384)]
    assert sizes[0] == sizes[1] > sizes[2] > sizes[3] > sizes[4]

    def ink_height(value):
        img = display.draw(np.full((4, 4), value), 0)
        x0, y0, x1, y1 = (int(v) for v in L.cell_px(0, 0))
        m = (x1 - x0) // 8  # clear of the rounded corners
        cell = img[y0 + m:y1 - m, x0 + m:x1 - m].astype(int)
        bg = np.array(hex_rgb(display.TILE_COLORS.get(value, display.SUPER_TILE)))
        rows = np.where((np.abs(cell - bg).sum(2) > 60).any(1))[0]
        return rows.max() - rows.min()

    assert ink_height(8) > ink_height(128) > ink_height(1024)


def test_score_and_game_over_change_the_picture():
    a, b = display.draw(BOARD, 10), display.draw(BOARD, 20)
    x0, y0, x1, y1 = (int(v) for v in L.board_px)
    assert np.any(a[:y0] != b[:y0]) and np.all(a[y0:] == b[y0:])  # only the score box differs
    over = display.draw(BOARD, 10, over=True)
    diff = np.abs(over.astype(int) - a).sum(2)
    assert diff[y0:y1, x0:x1].mean() > 20 and diff[:y0].max() == 0  # the overlay covers the board only


def test_draw_game_matches_draw():
    g = game.Game(seed=5)
    assert np.array_equal(display.draw_game(g), display.draw(g.board, g.score, over=g.over))


@pytest.mark.parametrize("board", [np.zeros((3, 3), int), np.full((4, 4), 3), np.full((4, 4), 2.5)])
def test_bad_boards_are_value_errors(board):
    with pytest.raises(ValueError):
        display.draw(board)


def test_uses_clear_sans_bold():
    assert display.font_path().name == "ClearSans-Bold.ttf"


def test_the_default_style_is_the_phones_own_look():
    assert np.array_equal(display.draw(BOARD, 7), display.draw(BOARD, 7, style=display.BAXTER))
    assert display.style("original") is display.ORIGINAL
    with pytest.raises(ValueError, match="original-desktop"):
        display.style("retro")


@pytest.mark.parametrize("value, css", [(2, 35), (64, 35), (128, 25), (512, 25), (1024, 15), (2048, 15), (4096, 10),
                                        (65536, 10)])
def test_the_original_style_has_the_small_screen_font_sizes(value, css):
    # The original's CSS below 520 px: tile 35 px, 128-512 25 px, 1024/2048 15 px, tile-super 10 px.
    assert display.tile_font_css(value, 57.5, display.ORIGINAL) == pytest.approx(css)
    assert display.tile_font_css(value, 106.25, display.ORIGINAL_DESKTOP) == pytest.approx(
        {35: 55, 25: 45, 15: 35, 10: 30}[css])


def test_the_original_glows_around_128_to_2048_and_not_around_super_tiles():
    def gap_colour(value, style):
        board = np.zeros((4, 4), np.int64)
        board[0, 0] = value
        img = display.draw(board, 0, style=style)
        x0, y0, x1, y1 = (int(v) for v in L.cell_px(0, 0))
        return img[(y0 + y1) // 2, x1 + 8].astype(int)  # in the gap right of the tile

    plain = gap_colour(2048, display.BAXTER)
    assert tuple(plain) == hex_rgb(display.BOARD)
    glow = gap_colour(2048, display.ORIGINAL)
    assert glow[0] > plain[0] + 10 and glow[1] > plain[1] + 10  # towards rgb(243, 215, 116)
    assert tuple(gap_colour(4096, display.ORIGINAL)) == tuple(plain)  # tile-super has no box-shadow
    assert tuple(gap_colour(64, display.ORIGINAL)) == tuple(plain)


def test_super_tiles_are_dark_with_small_numbers_in_the_original_style():
    def ink_height(value, style):
        img = display.draw(np.full((4, 4), value), 0, style=style)
        x0, y0, x1, y1 = (int(v) for v in L.cell_px(0, 0))
        m = (x1 - x0) // 8
        cell = img[y0 + m:y1 - m, x0 + m:x1 - m].astype(int)
        bg = np.array(hex_rgb(display.TILE_COLORS.get(value, display.SUPER_TILE)))
        rows = np.where((np.abs(cell - bg).sum(2) > 60).any(1))[0]
        return rows.max() - rows.min()

    assert ink_height(4096, display.ORIGINAL) < 0.75 * ink_height(4096, display.BAXTER)
    assert ink_height(8, display.ORIGINAL) > ink_height(128, display.ORIGINAL) > ink_height(1024, display.ORIGINAL)
    assert ink_height(1024, display.ORIGINAL) > ink_height(4096, display.ORIGINAL)


def test_scaled_styles_change_only_the_font_sizes():
    s = display.ORIGINAL.scaled([1, 1, 2, 1])
    assert s.font_css(1024, 57.5) == pytest.approx(30) and s.font_css(4096, 57.5) == pytest.approx(10)
    assert s.glow and s.name == "original"
    with pytest.raises(ValueError, match="4 font factors"):
        display.ORIGINAL.scaled([1, 1])
