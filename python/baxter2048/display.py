"""The phone's display: the 2048 screen drawn the way the original web game looks, at the phone's pixels.

The original (Gabriele Cirulli's 2048) on a small screen: page background #faf8ef, board #bbada0 with
10 CSS px gaps and rounded corners, empty cells #cdc1b4, each tile value with its own colour, dark text
#776e65 on 2 and 4 and light #f9f6f2 on the rest, Clear Sans Bold whose size shrinks as the number
gets more digits, a score box, and a translucent "Game over!" overlay on the board.

Our phone is 320 x 690 CSS px at a device pixel ratio of 2, i.e. 640 x 1380 screen pixels of 0.1 mm
(see scripts/make_scene.py). The board is the original's small-screen board, 280 CSS px square,
placed so that its centre is near the screen's centre (the hand camera looks at the screen's centre).
`draw(board, score)` returns the H x W x 3 uint8 image (row 0 = top of the screen) that the world
uploads as the screen texture; `LAYOUT.board_px` is where the touchscreen expects swipes to start.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from PIL import Image, ImageColor, ImageDraw, ImageFilter, ImageFont

from baxter2048 import _paths

FONT_PATHS = (
    _paths.font("ClearSans-Bold.ttf"),  # shipped in the package (assets/fonts/)
    Path("/usr/share/fonts/truetype/clear-sans/ClearSans-Bold.ttf"),  # Debian fonts-clear-sans
)

BACKGROUND = "#faf8ef"
BOARD = "#bbada0"
EMPTY_CELL = "#cdc1b4"
DARK_TEXT = "#776e65"
LIGHT_TEXT = "#f9f6f2"
SCORE_LABEL = "#eee4da"
BUTTON = "#8f7a66"
TILE_COLORS = {
    2: "#eee4da", 4: "#ede0c8", 8: "#f2b179", 16: "#f59563", 32: "#f67c5f", 64: "#f65e3b",
    128: "#edcf72", 256: "#edcc61", 512: "#edc850", 1024: "#edc53f", 2048: "#edc22e",
}
SUPER_TILE = "#3c3a32"  # every value beyond 2048
GAME_OVER_OVERLAY = (238, 228, 218, 186)  # rgba(238, 228, 218, 0.73)
HEADING_CSS = 80  # the title and the score boxes lie above this; nothing else is drawn there


@dataclass(frozen=True)
class Layout:
    """Where things are, in CSS px; `*_px` properties give screen pixels."""

    css_width: int = 320
    css_height: int = 690
    pixel_ratio: int = 2
    board_left: float = 20.0   # the original's 20 px page margin on small screens
    board_top: float = 200.0
    board_size: float = 280.0  # the original's small-screen game container
    gap: float = 10.0          # grid spacing
    radius_board: float = 6.0
    radius_tile: float = 3.0

    @property
    def size_px(self) -> tuple[int, int]:
        """(width, height) in screen pixels."""
        return self.css_width * self.pixel_ratio, self.css_height * self.pixel_ratio

    @property
    def cell_size(self) -> float:
        return (self.board_size - 5 * self.gap) / 4  # 57.5 CSS px

    @property
    def board_px(self) -> tuple[float, float, float, float]:
        """The board (game container) as (x0, y0, x1, y1) in screen pixels."""
        s = self.pixel_ratio
        return (self.board_left * s, self.board_top * s, (self.board_left + self.board_size) * s,
                (self.board_top + self.board_size) * s)

    def cell_px(self, row: int, col: int) -> tuple[float, float, float, float]:
        """Cell (row, col) as (x0, y0, x1, y1) in screen pixels."""
        s, c, g = self.pixel_ratio, self.cell_size, self.gap
        x0 = self.board_left + g + col * (c + g)
        y0 = self.board_top + g + row * (c + g)
        return x0 * s, y0 * s, (x0 + c) * s, (y0 + c) * s

    def cell_center_px(self, row: int, col: int) -> tuple[float, float]:
        x0, y0, x1, y1 = self.cell_px(row, col)
        return (x0 + x1) / 2, (y0 + y1) / 2


LAYOUT = Layout()


def font_path() -> Path:
    for p in FONT_PATHS:
        if p.exists():
            return p
    raise FileNotFoundError(
        "Clear Sans Bold not found (looked at " + ", ".join(map(str, FONT_PATHS)) +
        "); install Debian's fonts-clear-sans")


@functools.lru_cache(maxsize=64)
def _font(size_px: int) -> ImageFont.FreeTypeFont:
    return ImageFont.truetype(str(font_path()), size_px)


@dataclass(frozen=True)
class Style:
    """How tiles are drawn. Font sizes in CSS px for cells of `font_cell` CSS px (they scale with the
    cell size, as do the glow's): `font_steps` are (largest value, size) from small values up,
    `font_rest` the size of every larger value."""

    name: str
    font_steps: tuple[tuple[int, float], ...]
    font_rest: float
    font_cell: float
    glow: bool = False  # the original's box-shadow on 128..2048: a yellow halo and a 1 px inner light line

    def font_css(self, value: int, cell_css: float) -> float:
        size = next((s for largest, s in self.font_steps if value <= largest), self.font_rest)
        return size * cell_css / self.font_cell

    def scaled(self, factors) -> Style:
        """The style with each font size (the steps', then the rest's) times its factor."""
        factors = [float(f) for f in factors]
        if len(factors) != len(self.font_steps) + 1:
            raise ValueError(f"style {self.name}: {len(self.font_steps) + 1} font factors expected, got {len(factors)}")
        steps = tuple((v, size * f) for (v, size), f in zip(self.font_steps, factors))
        return replace(self, font_steps=steps, font_rest=self.font_rest * factors[-1])


# This project's phone look (the default): the original's wide-screen font sizes (55/45/35/30 px on its
# 106.25 px cells) by digit count -- 1-2, 3, 4, 5+ digits -- and no glow.
BAXTER = Style("baxter", ((64, 55.0), (512, 45.0), (8192, 35.0)), 30.0, 106.25)
# The original game on a small screen (its CSS below 520 px wide, the 280 px board we have): 35 px,
# 25 px on 128-512, 15 px on 1024 and 2048, 10 px on its `tile-super` (every value above 2048), with
# the glow.
ORIGINAL = Style("original", ((64, 35.0), (512, 25.0), (2048, 15.0)), 10.0, 57.5, glow=True)
# The original on a wide screen: 55/45/35 px and 30 px on `tile-super`, on 106.25 px cells.
ORIGINAL_DESKTOP = Style("original-desktop", ((64, 55.0), (512, 45.0), (2048, 35.0)), 30.0, 106.25, glow=True)
STYLES = {s.name: s for s in (BAXTER, ORIGINAL, ORIGINAL_DESKTOP)}
# The original's wide-screen proportions (a 500 px board with 15 px gaps) at our board's size: with
# ORIGINAL_DESKTOP it draws the wide page's board, scaled.
DESKTOP_LAYOUT = Layout(gap=Layout.board_size * 15.0 / 500.0)
# The glow of tile-128 .. tile-2048: box-shadow 0 0 30px 10px rgba(243, 215, 116, a), inset 0 0 0 1px
# rgba(255, 255, 255, b); its CSS px scale with the cell size as the style's fonts do (the small screen
# keeps the same px on its smaller cells).
GLOW_RGB = (243, 215, 116)
GLOW = {128: (0.2381, 0.14286), 256: (0.31746, 0.19048), 512: (0.39683, 0.2381), 1024: (0.47619, 0.28571),
        2048: (0.55556, 0.33333)}
GLOW_BLUR_CSS, GLOW_SPREAD_CSS = 30.0, 10.0


def style(name: str) -> Style:
    """The style called `name` (baxter, original, original-desktop)."""
    try:
        return STYLES[name]
    except KeyError:
        raise ValueError(f"unknown display style {name!r}: the styles are {', '.join(STYLES)}") from None


def tile_colors(value: int) -> tuple[str, str]:
    """(background, text) colours of a tile of this value (0 = an empty cell, no text)."""
    if value == 0:
        return EMPTY_CELL, EMPTY_CELL
    bg = TILE_COLORS.get(int(value), SUPER_TILE)
    return bg, DARK_TEXT if value in (2, 4) else LIGHT_TEXT


def tile_font_css(value: int, cell_css: float, style: Style = BAXTER) -> float:
    """Font size (CSS px) of a tile's number in `style`, for cells of cell_css CSS px."""
    return style.font_css(int(value), cell_css)


def _board_values(board) -> np.ndarray:
    a = np.asarray(board)
    if a.shape not in ((4, 4), (16,)):
        raise ValueError(f"board must have shape (4, 4) or (16,), got {a.shape}")
    a = a.reshape(4, 4)
    if a.dtype.kind not in "iu":
        raise ValueError(f"board must hold integer tile values, got dtype {a.dtype}")
    bad = [int(v) for v in a.ravel() if v != 0 and (v < 2 or int(v) & (int(v) - 1))]
    if bad:
        raise ValueError(f"board values must be 0 or powers of two >= 2, got {sorted(set(bad))}")
    return a.astype(np.int64)


def _blend(colour: str, over: tuple[int, int, int], alpha: float) -> tuple[int, int, int]:
    base = ImageColor.getrgb(colour)
    return tuple(round(b + alpha * (o - b)) for b, o in zip(base, over))


def _draw_glow(img: Image.Image, box, alpha: float, px_per_css: float, radius: float) -> Image.Image:
    """The original's halo (box-shadow 0 0 30px 10px) around the tile `box` (screen px): the tile
    grown by the spread, blurred (CSS blur radius = 2 sigma), composited at `alpha` in GLOW_RGB."""
    spread, sigma = GLOW_SPREAD_CSS * px_per_css, GLOW_BLUR_CSS * px_per_css / 2
    reach = int(math.ceil(spread + 3 * sigma))
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    wx0, wy0 = max(0, x0 - reach), max(0, y0 - reach)
    wx1, wy1 = min(img.width, x1 + reach), min(img.height, y1 + reach)
    mask = Image.new("L", (wx1 - wx0, wy1 - wy0), 0)
    ImageDraw.Draw(mask).rounded_rectangle(
        (x0 - spread - wx0, y0 - spread - wy0, x1 - 1 + spread - wx0, y1 - 1 + spread - wy0),
        radius=radius + spread, fill=255)
    mask = mask.filter(ImageFilter.GaussianBlur(sigma))
    a = np.asarray(mask, np.float32)[..., None] * (alpha / 255.0)
    window = np.asarray(img.crop((wx0, wy0, wx1, wy1)), np.float32)
    window += a * (np.asarray(GLOW_RGB, np.float32) - window)
    out = img.copy()
    out.paste(Image.fromarray(np.rint(window).astype(np.uint8)), (wx0, wy0))
    return out


def _draw_heading(d: ImageDraw.ImageDraw, layout: Layout, score: int, best: int | None) -> None:
    """The title on the left, the score boxes on the right: all above HEADING_CSS."""
    _draw_title(d, layout)
    _draw_scores(d, layout, score, best)


def _draw_title(d: ImageDraw.ImageDraw, layout: Layout) -> None:
    s = layout.pixel_ratio
    d.text((layout.board_left * s, 62 * s), "2048", font=_font(40 * s), fill=DARK_TEXT, anchor="ls")


def _draw_scores(d: ImageDraw.ImageDraw, layout: Layout, score: int, best: int | None) -> None:
    s = layout.pixel_ratio
    boxes = [("SCORE", int(score))] + ([("BEST", int(best))] if best is not None else [])
    right = (layout.board_left + layout.board_size) * s
    for label, number in reversed(boxes):
        text_w = max(_font(18 * s).getlength(str(number)), _font(11 * s).getlength(label))
        box_w = text_w + 24 * s
        x0 = right - box_w
        d.rounded_rectangle((x0, 18 * s, right, 70 * s), radius=3 * s, fill=BOARD)
        d.text(((x0 + right) / 2, 33 * s), label, font=_font(11 * s), fill=SCORE_LABEL, anchor="mm")
        d.text(((x0 + right) / 2, 54 * s), str(number), font=_font(18 * s), fill="white", anchor="mm")
        right = x0 - 5 * s


def _draw_tile(d: ImageDraw.ImageDraw, layout: Layout, style: Style, box, v: int) -> None:
    """A cell's tile (an empty cell for 0) in `box` (x0, y0, x1, y1 screen px), without its glow's halo."""
    s = layout.pixel_ratio
    x0, y0, x1, y1 = box
    bg, fg = tile_colors(v)
    d.rounded_rectangle((x0, y0, x1 - 1, y1 - 1), radius=layout.radius_tile * s, fill=bg)
    if style.glow and v in GLOW:
        line = _blend(bg, (255, 255, 255), GLOW[v][1])
        d.rounded_rectangle((x0, y0, x1 - 1, y1 - 1), radius=layout.radius_tile * s, outline=line, width=s)
    if v:
        size = round(style.font_css(v, layout.cell_size) * s)
        d.text(((x0 + x1) / 2, (y0 + y1) / 2), str(v), font=_font(size), fill=fg, anchor="mm")


def draw(board, score: int = 0, best: int | None = None, over: bool = False,
         layout: Layout = LAYOUT, style: Style = BAXTER) -> np.ndarray:
    """The screen showing `board` (4x4 tile values, row 0 at the top): H x W x 3 uint8, RGB, in `style`
    (BAXTER, the default, is the phone's look; ORIGINAL is the web game's on a small screen)."""
    values = _board_values(board)
    s = layout.pixel_ratio
    w, h = layout.size_px
    img = Image.new("RGB", (w, h), BACKGROUND)
    d = ImageDraw.Draw(img)

    _draw_heading(d, layout, score, best)
    d.text((layout.board_left * s, 110 * s), "Join the tiles, get to 2048!", font=_font(15 * s), fill=DARK_TEXT,
           anchor="ls")
    d.text((layout.board_left * s, 134 * s), "Swipe to move the tiles.", font=_font(13 * s), fill=DARK_TEXT,
           anchor="ls")

    # The board, its empty cells, then the tiles in the original's DOM order (column by column), so
    # that a later tile's glow lies over an earlier tile as in the browser.
    bx0, by0, bx1, by1 = layout.board_px
    d.rounded_rectangle((bx0, by0, bx1 - 1, by1 - 1), radius=layout.radius_board * s, fill=BOARD)
    cells = [(r, c) for c in range(4) for r in range(4)] if style.glow else [(r, c) for r in range(4) for c in range(4)]
    if style.glow:
        for r, c in cells:
            x0, y0, x1, y1 = layout.cell_px(r, c)
            d.rounded_rectangle((x0, y0, x1 - 1, y1 - 1), radius=layout.radius_tile * s, fill=EMPTY_CELL)
    for r, c in cells:
        v = int(values[r, c])
        x0, y0, x1, y1 = layout.cell_px(r, c)
        if style.glow and v in GLOW:
            img = _draw_glow(img, (x0, y0, x1, y1), GLOW[v][0], s * layout.cell_size / style.font_cell,
                             layout.radius_tile * s)
            d = ImageDraw.Draw(img)
        _draw_tile(d, layout, style, (x0, y0, x1, y1), v)

    d.text((layout.board_left * s, (layout.board_top + layout.board_size + 40) * s),
           "HOW TO PLAY: swipe to move all tiles.", font=_font(12 * s), fill=DARK_TEXT, anchor="ls")
    d.text((layout.board_left * s, (layout.board_top + layout.board_size + 60) * s),
           "Two equal tiles merge into one!", font=_font(12 * s), fill=DARK_TEXT, anchor="ls")

    if over:
        overlay = Image.new("RGBA", (w, h), (0, 0, 0, 0))
        od = ImageDraw.Draw(overlay)
        od.rounded_rectangle((bx0, by0, bx1 - 1, by1 - 1), radius=layout.radius_board * s, fill=GAME_OVER_OVERLAY)
        img = Image.alpha_composite(img.convert("RGBA"), overlay).convert("RGB")
        d = ImageDraw.Draw(img)
        cx, cy = (bx0 + bx1) / 2, (by0 + by1) / 2
        d.text((cx, cy - 20 * s), "Game over!", font=_font(30 * s), fill=DARK_TEXT, anchor="mm")
        bw, bh = 100 * s, 40 * s
        d.rounded_rectangle((cx - bw / 2, cy + 20 * s, cx + bw / 2, cy + 20 * s + bh), radius=3 * s, fill=BUTTON)
        d.text((cx, cy + 20 * s + bh / 2), "Try again", font=_font(16 * s), fill=LIGHT_TEXT, anchor="mm")
    return np.asarray(img, dtype=np.uint8).copy()


# -------------------------------------------------------------------- the same pictures from cached parts
def draw_cached(board, score: int = 0, over: bool = False, layout: Layout = LAYOUT) -> np.ndarray:
    """draw(board, score, over=over, layout=layout), pixel for pixel, put together from cached parts (a
    fraction of a millisecond where draw takes several): the page with an empty board, the heading of
    this score, and each tile cut from a drawing of a board full of its value (a tile's pixels depend on
    its value and cell only: the default style draws no glow beyond the cell). A game-over screen is
    drawn afresh."""
    values = _board_values(board)
    if over:
        return draw(values, score, over=True, layout=layout)
    img = _blank_page(layout).copy()
    heading = _heading(int(score), layout)
    img[: heading.shape[0]] = heading
    windows = _cell_windows(layout)
    for i in np.flatnonzero(values):
        img[windows[i]] = _tile(int(values.flat[i]), int(i), layout)
    return img


@functools.lru_cache(maxsize=256)
def _tile(value: int, cell: int, layout: Layout) -> np.ndarray:
    """The window of `cell` (row-major index) with a tile of `value`: the tile drawn alone on the blank
    page's window where the cells lie on whole pixels (PIL draws the same pixels moved by a whole number),
    else cut out of a drawing of a board full of `value`."""
    rows, cols = _cell_windows(layout)[cell]
    x0, y0, x1, y1 = layout.cell_px(*divmod(cell, 4))
    if not all(float(v).is_integer() for v in (x0, y0, x1, y1)):
        return _tiles(value, layout)[rows, cols]
    window = Image.fromarray(_blank_page(layout)[rows, cols])  # the empty cell lies under the tile's own shape
    _draw_tile(ImageDraw.Draw(window), layout, BAXTER, (x0 - cols.start, y0 - rows.start, x1 - cols.start,
                                                       y1 - rows.start), value)
    out = np.asarray(window, dtype=np.uint8).copy()
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=4)
def _cell_windows(layout: Layout) -> tuple[tuple[slice, slice], ...]:
    """Rows and columns of each cell (row by row) with a margin of board around it (less than half the gap)."""
    margin = max(0, int(layout.gap * layout.pixel_ratio / 2) - 1)
    out = []
    for r in range(4):
        for c in range(4):
            x0, y0, x1, y1 = layout.cell_px(r, c)
            out.append((slice(max(0, math.floor(y0) - margin), math.ceil(y1) + margin),
                        slice(max(0, math.floor(x0) - margin), math.ceil(x1) + margin)))
    return tuple(out)


@functools.lru_cache(maxsize=4)
def _blank_page(layout: Layout) -> np.ndarray:
    img = draw(np.zeros((4, 4), np.int64), 0, layout=layout)
    img.setflags(write=False)
    return img


@functools.lru_cache(maxsize=32)
def _heading(score: int, layout: Layout) -> np.ndarray:
    """The rows above HEADING_CSS as draw() draws them for `score`."""
    img = _title(layout).copy()
    _draw_scores(ImageDraw.Draw(img), layout, score, None)
    out = np.asarray(img, dtype=np.uint8).copy()
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=4)
def _title(layout: Layout) -> Image.Image:
    """The rows above HEADING_CSS with the title alone (copied before use)."""
    w, _ = layout.size_px
    img = Image.new("RGB", (w, HEADING_CSS * layout.pixel_ratio), BACKGROUND)
    _draw_title(ImageDraw.Draw(img), layout)
    return img


@functools.lru_cache(maxsize=32)
def _tiles(value: int, layout: Layout) -> np.ndarray:
    """The screen with every cell holding `value` (each tile is cut out of it)."""
    img = draw(np.full((4, 4), value, np.int64), 0, layout=layout)
    img.setflags(write=False)
    return img


def draw_game(game, best: int | None = None, layout: Layout = LAYOUT, style: Style = BAXTER) -> np.ndarray:
    """The screen for a baxter2048.game.Game (its board, score and game-over state)."""
    return draw(game.board, int(game.score), best=best, over=bool(game.over), layout=layout, style=style)
