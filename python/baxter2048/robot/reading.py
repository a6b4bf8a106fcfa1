"""The reading checks: what the game's rules say a reading after a move may be, and how several
readings of one board combine. They know the game, not the world."""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter2048 import game as game_mod
from baxter2048.vision import BoardReading


def legal_successors(prev: np.ndarray, action: int) -> tuple[np.ndarray, bool]:
    """(slid board, moved) for a board and an action."""
    after, _ = game_mod.slide(prev, action)
    return after, not np.array_equal(after, prev)


def terminal_successors(prev: np.ndarray, action: int) -> tuple[int, int]:
    """(terminal, total): how many of the boards (prev, action) can lead to (any empty cell of the
    slid board, a 2 or a 4) have no legal move."""
    after, moved = legal_successors(prev, action)
    if not moved:
        return 0, 0
    terminal = total = 0
    for r, c in np.argwhere(after == 0):
        for v in (2, 4):
            b = after.copy()
            b[r, c] = v
            total += 1
            terminal += not game_mod.legal_actions(b)
    return terminal, total


def is_successor(prev: np.ndarray, action: int, reading: np.ndarray) -> bool:
    """Is `reading` the board `prev` slid by `action` with one new 2 or 4 in an empty cell?"""
    after, moved = legal_successors(prev, action)
    if not moved:
        return False
    diff = reading != after
    if diff.sum() != 1:
        return False
    r, c = np.argwhere(diff)[0]
    return after[r, c] == 0 and reading[r, c] in (2, 4)


def _spawned(board: np.ndarray, action: int):
    """Every board `action` can lead to from `board`: its slide and merges, then a new 2 or 4 on one
    of the empty cells (none when the move changes nothing)."""
    after, moved = legal_successors(board, action)
    if not moved:
        return
    for r, c in np.argwhere(after == 0):
        for v in (2, 4):
            b = after.copy()
            b[r, c] = v
            yield b


def _outcomes(prev: np.ndarray, max_repeats: int):
    """(action, depth, board) for every board one direction applied 1 .. max_repeats times (each
    followed by a new 2 or 4) can lead to from prev; depth 0 is one application."""
    for action in range(4):
        level = [np.asarray(prev, dtype=np.int64)]
        for depth in range(max_repeats):
            nxt = []
            for board in level:
                for b in _spawned(board, action):
                    yield action, depth, b
                    nxt.append(b)
            level = nxt


def repeated_successor(prev: np.ndarray, action: int, reading: np.ndarray, max_repeats: int = 3) -> int:
    """How many times `action` was applied to `prev` (each followed by a new 2 or 4) to give `reading`,
    for 2 .. max_repeats; 0 if no such sequence. A swipe the touchscreen splits into pieces (the
    stylus bouncing on the glass) can register its gesture more than once."""
    target = np.asarray(reading).tobytes()
    level = {np.asarray(prev, dtype=np.int64).tobytes(): np.asarray(prev, dtype=np.int64)}
    for repeats in range(1, max_repeats + 1):
        nxt = {}
        for board in level.values():
            for b in _spawned(board, action):
                nxt[b.tobytes()] = b
        if repeats >= 2 and target in nxt:
            return repeats
        level = nxt
    return 0


def unchanged_only(prev: np.ndarray, reading: np.ndarray, trusted: np.ndarray, max_repeats: int = 2) -> bool:
    """Do the `trusted` cells of `reading` (some, not all) say the board is still `prev`: they equal
    prev's, and no board that one move of any direction, or the same move repeated up to max_repeats
    times (a gesture the app applied more than once), can lead to from prev agrees with them?"""
    trusted = np.asarray(trusted, dtype=bool)
    if trusted.all() or not trusted.any() or not np.array_equal(reading[trusted], prev[trusted]):
        return False
    return not any(np.array_equal(b[trusted], reading[trusted]) for _, _, b in _outcomes(prev, max_repeats))


def unique_successor(prev: np.ndarray, action: int, reading: np.ndarray, trusted: np.ndarray,
                     max_repeats: int = 2) -> np.ndarray | None:
    """The one board `action` can lead to from `prev` (its slide, a new 2 or 4) whose `trusted` cells
    are `reading`'s, when no other outcome agrees with them too: prev unchanged, another board of
    `action`, a board of another direction, or of `action` applied up to max_repeats times. None
    otherwise (the untrusted cells -- a glare patch over them -- would have to decide)."""
    trusted = np.asarray(trusted, dtype=bool)
    reading = np.asarray(reading)
    if not trusted.any():
        return None

    def agrees(b: np.ndarray) -> bool:
        return bool(np.array_equal(b[trusted], reading[trusted]))

    found = [b for b in _spawned(prev, action) if agrees(b)]
    if len(found) != 1 or agrees(np.asarray(prev)):
        return None
    if any((other != action or depth > 0) and agrees(b) for other, depth, b in _outcomes(prev, max_repeats)):
        return None
    return found[0]


def fuse(fused: BoardReading | None, reading: BoardReading, threshold: float) -> BoardReading:
    """Two readings of the same board as one: per cell the more confident. When both read a cell
    confidently and disagree, the board changed between them: the new reading alone."""
    if fused is None or not fused.found or not reading.found:
        return reading
    both = (fused.confidence >= threshold) & (reading.confidence >= threshold)
    if (both & (fused.values != reading.values)).any():
        return reading
    newer = reading.confidence >= fused.confidence
    return dataclasses.replace(reading, values=np.where(newer, reading.values, fused.values),
                               confidence=np.maximum(reading.confidence, fused.confidence))
