"""The 2048 game: the original web game's rules on the C++ bitboard engine.

Boards are 4x4 arrays of tile values (0 = empty, 2, 4, ...), row 0 at the top. Actions are
0 up, 1 right, 2 down, 3 left, or the words "up", "right", "down", "left".
"""

from __future__ import annotations

import numpy as np

from baxter2048._core import game as _g

Direction = _g.Direction  # UP, RIGHT, DOWN, LEFT; int(d) is the action, as everywhere in the project
ACTIONS = tuple(_g.direction_name(d) for d in Direction.__members__.values())  # "up", "right", "down", "left"
UP, RIGHT, DOWN, LEFT = (int(d) for d in Direction.__members__.values())
MAX_BITBOARD_TILE = _g.MAX_BITBOARD_TILE  # 32768: the largest tile the 4-bit-a-cell engine holds

to_bits = _g.to_bits
from_bits = _g.from_bits
slide_bits = _g.slide_bits
legal_mask_bits = _g.legal_mask_bits
exponents_bits = _g.exponents_bits
heuristics_bits = _g.heuristics_bits
play_random = _g.play_random
play_random_game = _g.play_random_game


def parse_action(action) -> int:
    """A Direction, 0..3 or a direction word (any case) -> 0..3; ValueError for anything else."""
    return int(_g.parse_direction(action))


def direction_name(action) -> str:
    """'up', 'right', 'down' or 'left' for anything parse_action accepts."""
    return _g.direction_name(action)


MAX_TILE = 65536  # the largest tile value a board may hold (DESIGN.md: 0 = empty, 2, 4, ..., 65536)


def check_board(board) -> np.ndarray:
    """The one board validation: a (4, 4) or (16,) array of tile values (0 or a power of two from 2 to
    MAX_TILE; integral floats accepted) -> int64 4x4. ValueError naming the first bad cell otherwise."""
    a = np.asarray(board)
    if a.shape not in ((4, 4), (16,)):
        raise ValueError(f"board must have shape (4, 4) or (16,), got {a.shape}")
    if a.dtype.kind not in "iuf":
        raise ValueError(f"board must hold integer tile values, got dtype {a.dtype}")
    flat = a.reshape(16)
    if a.dtype.kind == "f" and not np.all(flat == np.round(flat)):
        raise ValueError("board must hold integer tile values, got non-integral floats")
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(flat) if a.dtype.kind == "f" else np.ones(16, bool)
        values = np.where(finite, flat, -1).astype(np.int64)
    is_tile = finite & (values == flat) & ((values == 0) | ((values >= 2) & (values & (values - 1) == 0)))
    is_tile &= values <= MAX_TILE
    if not is_tile.all():
        i = int(np.flatnonzero(~is_tile)[0])
        v = flat[i]
        why = ("is not an integer" if not finite[i] or values[i] != v else "is negative" if values[i] < 0
               else f"is above the largest tile {MAX_TILE}" if values[i] > MAX_TILE
               else "is not a power of two (tiles are 0 or 2, 4, 8, ...)")
        raise ValueError(f"board cell (row {i // 4}, column {i % 4}) holds {v!r}, which {why}")
    return values.reshape(4, 4)


def slide(board, action) -> tuple[np.ndarray, int]:
    """The board after sliding and merging (before a tile is added) and the score gained."""
    after, gain = _g.slide(check_board(board), parse_action(action))
    return after, int(gain)


def legal_actions(board) -> list[int]:
    bits = to_bits(check_board(board))
    mask = int(legal_mask_bits(np.array([bits], dtype=np.uint64))[0].dot([1, 2, 4, 8]))
    return [a for a in range(4) if mask >> a & 1]


# --- the paper's four heuristics (on tile exponents) and their weighted sum ----------------------
def monotonicity(board) -> float:
    """0 when every row and column is sorted; more negative the further from it."""
    return _g.monotonicity(to_bits(check_board(board)))


def smoothness(board) -> float:
    """Minus the summed exponent differences between neighbouring tiles (empties skipped)."""
    return _g.smoothness(to_bits(check_board(board)))


def free_tiles(board) -> int:
    return _g.free_tiles(to_bits(check_board(board)))


def max_value(board) -> int:
    """The largest tile's exponent (11 for 2048)."""
    return _g.max_value(to_bits(check_board(board)))


def evaluate(board, w_monotonicity=1.0, w_smoothness=0.1, w_free_tiles=2.7, w_max_value=1.0) -> float:
    """Weighted evaluation: w_m*mono + w_s*smooth + w_f*log(free+1) + w_x*max."""
    return _g.evaluate(to_bits(check_board(board)), w_monotonicity, w_smoothness, w_free_tiles, w_max_value)


class Game:
    """One game. The same seed gives the same game (spawns come from xoshiro256** seeded by it)."""

    def __init__(self, seed: int = 0, *, _core=None):
        if _core is None:
            if not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
            _core = _g.Game(int(seed))
        self._g = _core
        self.seed = int(seed)

    @classmethod
    def from_board(cls, board, seed: int = 0) -> Game:
        """A game starting from `board` (no tile added); later spawns use `seed`."""
        return cls(seed, _core=_g.Game.from_bits(to_bits(check_board(board)), int(seed)))

    @property
    def board(self) -> np.ndarray:
        return from_bits(self._g.bits)

    @property
    def bits(self) -> int:
        return self._g.bits

    @property
    def score(self) -> int:
        return self._g.score

    @property
    def moves(self) -> int:
        return self._g.moves

    @property
    def over(self) -> bool:
        return self._g.over

    @property
    def max_tile(self) -> int:
        e = self._g.max_exponent
        return 1 << e if e else 0

    @property
    def reached_2048_at(self) -> int | None:
        """Number of moves made when 2048 first appeared, or None."""
        return self._g.reached_2048_at

    @property
    def won(self) -> bool:
        return self._g.reached_2048_at is not None

    def legal_actions(self) -> list[int]:
        mask = self._g.legal_mask
        return [a for a in range(4) if mask >> a & 1]

    def step(self, action) -> tuple[bool, int]:
        """Slide; if the board changed, add a tile. Returns (moved, gain)."""
        moved, gain = self._g.step(parse_action(action))
        return bool(moved), int(gain)

    def copy(self) -> Game:
        g = Game(self.seed, _core=self._g.copy())
        return g

    def __repr__(self) -> str:
        return f"Game(seed={self.seed}, score={self.score}, moves={self.moves}, max_tile={self.max_tile})"


def random_moves(g: Game, seed: int, moves: int):
    """Plays up to `moves` uniformly random legal moves on `g` (numpy's generator seeded `seed`), yielding
    `g` after each; it stops early at the game's end."""
    rng = np.random.default_rng(seed)
    for _ in range(moves):
        if g.over:
            break
        g.step(int(rng.choice(g.legal_actions())))
        yield g


def render_text(board, score: int | None = None) -> str:
    """A board as a box of text for terminals."""
    b = check_board(board)
    width = max(5, max(len(str(int(v))) for v in b.flat) + 2)
    line = "+" + "+".join("-" * width for _ in range(4)) + "+"
    rows = [line]
    for r in range(4):
        rows.append("|" + "|".join((str(int(v)) if v else ".").center(width) for v in b[r]) + "|")
        rows.append(line)
    if score is not None:
        rows.append(f"score {score}")
    return "\n".join(rows)
