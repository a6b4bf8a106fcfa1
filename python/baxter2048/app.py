"""The 2048 app on the phone: what its screen shows at a given world time.

The original web game animates every move: the tiles slide to their new cells (`slide_ms`, CSS
ease-in-out), then the new tile appears (scale and opacity 0 -> 1) and each merged tile pops
(scale 0 -> 1.2 -> 1) over `pop_ms` (CSS ease), the merged tile on top of the two it came from. A
capture in that window sees a board in motion. Now and then a notification banner covers the top third
of the screen: after each move with probability `overlay_prob`, for a duration drawn in
[overlay_min_s, overlay_max_s]. A frozen app (`freeze(start, end)`, an injected fault) shows what it
showed at the freeze's start until its end.

    app = PhoneApp.from_reality(reality)          # the app's fields of a reality.Reality
    app.show(game.board, game.score, game.over)   # a settled screen (a new game)
    app.move(t, before, action, game.board, game.score, game.over)   # a move made at world time t
    app.picture_key(t) != last_key  ->  rgb = app.draw(t)             # what the screen shows at t

A settled screen is `display.draw(board, score, over=over)` exactly, so with no timing and no banner
(the ideal world) the app shows what the display draws. Moving pictures are composed from that
drawing: an empty board, and tiles cut out of the display's own tiles, moved and scaled.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw

from baxter2048 import display
from baxter2048 import game as game_mod

FRAME_HZ = 60.0  # the phone's refresh: a moving picture changes at most this often
BANNER = (48, 48, 52)
BANNER_TEXT = (235, 235, 240)


def cubic_bezier(x1: float, y1: float, x2: float, y2: float):
    """A CSS timing function cubic-bezier(x1, y1, x2, y2): progress in [0, 1] -> eased progress."""

    def f(s: float) -> float:
        if s <= 0.0:
            return 0.0
        if s >= 1.0:
            return 1.0
        t = s
        for _ in range(8):  # Newton on x(t) = s; x is monotonic for CSS curves
            x = 3 * (1 - t) ** 2 * t * x1 + 3 * (1 - t) * t * t * x2 + t**3 - s
            dx = 3 * (1 - t) ** 2 * x1 + 6 * (1 - t) * t * (x2 - x1) + 3 * t * t * (1 - x2)
            if abs(dx) < 1e-9:
                break
            t = min(1.0, max(0.0, t - x / dx))
        return 3 * (1 - t) ** 2 * t * y1 + 3 * (1 - t) * t * t * y2 + t**3

    return f


EASE = cubic_bezier(0.25, 0.1, 0.25, 1.0)
EASE_IN_OUT = cubic_bezier(0.42, 0.0, 0.58, 1.0)


def _lines(action: int) -> list[list[tuple[int, int]]]:
    """The board's four lines for a move, each from the cell the tiles slide toward."""
    r = range(4)
    return {0: [[(i, c) for i in r] for c in r], 1: [[(rr, 3 - i) for i in r] for rr in r],
            2: [[(3 - i, c) for i in r] for c in r], 3: [[(rr, i) for i in r] for rr in r]}[action]


def tile_motions(board, action) -> list[tuple[tuple[int, int], tuple[int, int], int, bool]]:
    """(from cell, to cell, value, merges) of every tile of `board` under `action` (the game's rule:
    each tile merges at most once, the pair nearest the wall first). A tile that merges ends under
    the merged tile."""
    b = np.asarray(board).reshape(4, 4)
    out = []
    for line in _lines(game_mod.parse_action(action)):
        pos, last, last_i = -1, None, -1  # the last target's value while it can still merge, its motion
        for cell in line:
            v = int(b[cell])
            if v == 0:
                continue
            if last == v:
                out[last_i] = out[last_i][:3] + (True,)
                out.append((cell, line[pos], v, True))
                last = None
            else:
                pos += 1
                out.append((cell, line[pos], v, False))
                last, last_i = v, len(out) - 1
    return out


@dataclass
class _Move:
    time: float
    motions: list
    spawn: tuple[int, int] | None
    after: np.ndarray
    score: int
    over: bool


class PhoneApp:
    """The game's screen as a function of world time (see the module doc)."""

    def __init__(self, layout: display.Layout = display.LAYOUT, slide_ms: float = 0.0, pop_ms: float = 0.0,
                 overlay_prob: float = 0.0, overlay_min_s: float = 1.0, overlay_max_s: float = 3.0,
                 rng: np.random.Generator | None = None):
        if slide_ms < 0 or pop_ms < 0 or not 0 <= overlay_prob <= 1 or overlay_min_s > overlay_max_s:
            raise ValueError(f"app timing out of range: slide_ms {slide_ms}, pop_ms {pop_ms}, overlay_prob "
                             f"{overlay_prob}, overlay {overlay_min_s}..{overlay_max_s} s")
        self.layout = layout
        self.slide_s, self.pop_s = slide_ms / 1000.0, pop_ms / 1000.0
        self.overlay_prob, self.overlay_min_s, self.overlay_max_s = overlay_prob, overlay_min_s, overlay_max_s
        self._rng = rng if rng is not None else np.random.default_rng(0)
        self._board = np.zeros((4, 4), np.int64)
        self._score, self._over = 0, False
        self._version = 0  # bumps with every new settled state
        self._move: _Move | None = None
        self.banners: list[tuple[float, float]] = []  # (start, end) world times
        self._freeze: tuple[float, float] | None = None  # (start, end) world times

    @classmethod
    def from_reality(cls, reality, layout: display.Layout = display.LAYOUT) -> PhoneApp:
        """The app with `reality`'s app fields (None: the ideal, instantaneous app); its banners are
        drawn from the reality's "app_overlays" stream."""
        if reality is None:
            return cls(layout)
        a = reality.app
        return cls(layout, a.slide_ms, a.pop_ms, a.overlay_prob, a.overlay_min_s, a.overlay_max_s,
                   reality.stream("app_overlays"))

    # ---------------------------------------------------------------- what happens
    def show(self, board, score: int = 0, over: bool = False) -> None:
        """A settled screen now: `board` (a new game, or a game shown without animation)."""
        self._board = np.asarray(board, np.int64).reshape(4, 4).copy()
        self._score, self._over = int(score), bool(over)
        self._move = None
        self._version += 1

    def settle(self) -> None:
        """Ends any animation, banner and freeze now (the world's clock was set back, e.g. by a reset)."""
        self.show(self._board, self._score, self._over)
        self.banners = []
        self._freeze = None

    def freeze(self, start: float, end: float) -> None:
        """The app hangs from world time `start` to `end`: its screen stays as it was at `start` (the
        world, which owns the gestures, ignores those that come meanwhile)."""
        if not end >= start:
            raise ValueError(f"a freeze must end after it starts: {start} .. {end}")
        self._freeze = (float(start), float(end))

    def frozen(self, time: float) -> bool:
        f = self._freeze
        return f is not None and f[0] <= time < f[1]

    def _shown_at(self, time: float) -> float:
        """The time whose picture the screen shows at `time` (a frozen app's: the freeze's start)."""
        return self._freeze[0] if self.frozen(time) else time

    def move(self, time: float, before, action, after, score: int, over: bool) -> None:
        """The game moved at world time `time` from `before` by `action` to `after` (the slid board
        plus the new tile): the tiles slide, the new tile appears, merged tiles pop; maybe a banner."""
        before = np.asarray(before, np.int64).reshape(4, 4)
        after = np.asarray(after, np.int64).reshape(4, 4)
        slid, _ = game_mod.slide(before, action)
        new = np.argwhere((slid == 0) & (after != 0))
        spawn = tuple(int(v) for v in new[0]) if len(new) else None
        self._board, self._score, self._over = after.copy(), int(score), bool(over)
        self._version += 1
        self._move = _Move(float(time), tile_motions(before, action), spawn, after.copy(), int(score), bool(over))
        # Two draws a move whatever the probability, so the same seed gives the same banners.
        u, length = self._rng.random(), self._rng.uniform(self.overlay_min_s, self.overlay_max_s)
        if u < self.overlay_prob:
            self.banners.append((float(time), float(time) + float(length)))

    # ---------------------------------------------------------------- what the screen shows
    def showing(self, board, score: int, over: bool) -> bool:
        """The app's state is this board, score and end (its picture may still be moving)."""
        return (np.array_equal(np.asarray(board).reshape(4, 4), self._board) and int(score) == self._score
                and bool(over) == self._over)

    def banner_on(self, time: float) -> bool:
        return any(t0 <= time < t1 for t0, t1 in self.banners)

    def settled(self, time: float) -> bool:
        """No animation is running at `time` (a banner may still cover the top)."""
        m = self._move
        return m is None or time >= m.time + self.slide_s + self.pop_s

    def picture_key(self, time: float):
        """Equal keys, equal pictures: the state shown, the animation's frame (at FRAME_HZ), the banner."""
        time = self._shown_at(time)
        return (self._version, None if self.settled(time) else self._frame(time), self.banner_on(time))

    def _frame(self, time: float) -> int:
        return max(0, int(np.floor((time - self._move.time) * FRAME_HZ)))

    def draw(self, time: float) -> np.ndarray:
        """The screen at world time `time`: H x W x 3 uint8 RGB."""
        time = self._shown_at(time)
        if self.settled(time):
            img = display.draw_cached(self._board, self._score, over=self._over, layout=self.layout)
        else:
            img = self._moving(self._move.time + self._frame(time) / FRAME_HZ)
        if self.banner_on(time):
            img = self._with_banner(img)
        return img

    # ---------------------------------------------------------------- drawing
    def _moving(self, time: float) -> np.ndarray:
        m, lay = self._move, self.layout
        img = _empty_board(m.score, lay).copy()
        t = time - m.time
        if t < self.slide_s:
            p = EASE_IN_OUT(t / self.slide_s)
            for (r0, c0), (r1, c1), v, _ in m.motions:
                x0, y0 = lay.cell_px(r0, c0)[:2]
                x1, y1 = lay.cell_px(r1, c1)[:2]
                _paste(img, _sprite(v, lay), x0 + (x1 - x0) * p, y0 + (y1 - y0) * p, 1.0, 1.0)
            return img
        s = (t - self.slide_s) / self.pop_s if self.pop_s > 0 else 1.0
        for _, to, v, _ in m.motions:  # every tile where it landed, the merging pair beneath the merged tile
            x, y = lay.cell_px(*to)[:2]
            _paste(img, _sprite(v, lay), x, y, 1.0, 1.0)
        # The pop's keyframes 0 -> 1.2 -> 1, each half eased on its own (as CSS times keyframes).
        pop = 1.2 * EASE(2 * s) if s < 0.5 else 1.2 - 0.2 * EASE(2 * s - 1)
        e = EASE(s)
        for cell in sorted({to for _, to, _, merges in m.motions if merges}):
            x, y = lay.cell_px(*cell)[:2]
            _paste(img, _sprite(int(m.after[cell]), lay), x, y, pop, 1.0)
        if m.spawn is not None:
            x, y = lay.cell_px(*m.spawn)[:2]
            _paste(img, _sprite(int(m.after[m.spawn]), lay), x, y, e, e)
        return img

    def _with_banner(self, img: np.ndarray) -> np.ndarray:
        rgb, mask = _banner(self.layout, img.shape[:2])
        np.copyto(img[: mask.shape[0]], rgb, where=mask)
        return img


def draw_banner(img: np.ndarray, layout: display.Layout = display.LAYOUT) -> np.ndarray:
    """The notification banner drawn over `img` (a new array): a rounded box over the top third with
    its text."""
    h, w = img.shape[:2]
    s = layout.pixel_ratio
    pil = Image.fromarray(img)
    d = ImageDraw.Draw(pil)
    d.rounded_rectangle((4 * s, 4 * s, w - 4 * s, h // 3), radius=12 * s, fill=BANNER)
    d.text((16 * s, 30 * s), "Messages  now", font=display._font(12 * s), fill=BANNER_TEXT, anchor="ls")
    d.text((16 * s, 56 * s), "New message", font=display._font(16 * s), fill=BANNER_TEXT, anchor="ls")
    d.text((16 * s, 80 * s), "Are you still playing 2048?", font=display._font(13 * s), fill=BANNER_TEXT,
           anchor="ls")
    return np.asarray(pil, dtype=np.uint8).copy()


@functools.lru_cache(maxsize=4)
def _banner(layout: display.Layout, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(rgb, mask) of the banner over the screen's top rows, mask per channel: where it covers them
    (the box is drawn opaque and without anti-aliasing, its text on the box), drawn over black and over
    white."""
    rows = shape[0] // 3 + 1
    black = draw_banner(np.zeros((*shape, 3), np.uint8), layout)[:rows]
    white = draw_banner(np.full((*shape, 3), 255, np.uint8), layout)[:rows]
    mask = np.repeat(np.all(black == white, axis=2, keepdims=True), 3, axis=2)
    for a in (black, mask):
        a.setflags(write=False)
    return black, mask


# -------------------------------------------------------------------- tiles cut out of the display's drawing
@functools.lru_cache(maxsize=8)
def _empty_board(score: int, layout: display.Layout) -> np.ndarray:
    img = display.draw_cached(np.zeros((4, 4), np.int64), score, layout=layout)
    img.setflags(write=False)
    return img


@functools.lru_cache(maxsize=32)
def _sprite(value: int, layout: display.Layout) -> tuple[np.ndarray, np.ndarray]:
    """(rgb, mask) of a tile of `value` as the display draws it: the cell's pixels, and where the
    rounded tile covers them."""
    board = np.zeros((4, 4), np.int64)
    board[0, 0] = value
    x0, y0, x1, y1 = (int(round(v)) for v in layout.cell_px(0, 0))
    rgb = display.draw(board, 0, layout=layout)[y0:y1, x0:x1].copy()
    empty = _empty_board(0, layout)[y0:y1, x0:x1]
    board_rgb = np.array(Image.new("RGB", (1, 1), display.BOARD)).reshape(3)
    mask = np.any(empty != board_rgb, axis=2)
    return rgb, mask


def _paste(img: np.ndarray, sprite: tuple[np.ndarray, np.ndarray], x: float, y: float, scale: float,
           alpha: float) -> None:
    """Draws a tile sprite whose unscaled top-left corner is at (x, y), scaled about its centre."""
    rgb, mask = sprite
    if scale <= 0 or alpha <= 0:
        return
    h, w = mask.shape
    if scale != 1.0:
        sw, sh = max(1, int(round(w * scale))), max(1, int(round(h * scale)))
        rgb = np.asarray(Image.fromarray(rgb).resize((sw, sh), Image.BILINEAR))
        mask = np.asarray(Image.fromarray(mask.astype(np.uint8) * 255).resize((sw, sh), Image.NEAREST)) > 0
        x, y = x + (w - sw) / 2, y + (h - sh) / 2
        h, w = sh, sw
    xi, yi = int(round(x)), int(round(y))
    H, W = img.shape[:2]
    a0, b0 = max(0, -yi), max(0, -xi)
    a1, b1 = min(h, H - yi), min(w, W - xi)
    if a1 <= a0 or b1 <= b0:
        return
    dst = img[yi + a0:yi + a1, xi + b0:xi + b1]
    m = mask[a0:a1, b0:b1]
    src = rgb[a0:a1, b0:b1]
    if alpha >= 1.0:
        np.copyto(dst, src, where=np.repeat(m[..., None], 3, axis=2))
    else:
        dst[m] = np.round(dst[m] * (1 - alpha) + src[m] * alpha).astype(np.uint8)
