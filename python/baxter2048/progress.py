"""Progress output that suits where it goes: redrawn in place on a terminal; without one (a log, CI, a
pipe) one line every few seconds, instead of carriage-return redraws that a log keeps as one
enormous line.

`configure()` (the CLI calls it first) sets that up for every tqdm bar of the process and of the
processes it starts; `StatusLine` does the same for a hand-written status line.
"""

from __future__ import annotations

import os
import sys
import time

LOG_INTERVAL_S = 5.0  # without a terminal: at most one progress line this often


def is_terminal(stream) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def configure(stream=None, interval_s: float = LOG_INTERVAL_S) -> None:
    """Without a terminal on `stream` (default stderr): every tqdm bar made after this writes a whole
    line at most every interval_s. tqdm reads its TQDM_* defaults when it is first imported, so call
    this before anything imports tqdm; a variable the user has set is kept."""
    if is_terminal(stream if stream is not None else sys.stderr):
        return
    os.environ.setdefault("TQDM_MININTERVAL", str(interval_s))
    os.environ.setdefault("TQDM_MAXINTERVAL", str(max(interval_s, 10.0)))
    os.environ.setdefault("TQDM_BAR_FORMAT", "{l_bar}{bar}{r_bar}\n")  # each refresh ends its line


class StatusLine:
    """One line of status: `update(text)` redraws it in place on a terminal; without one it prints the
    text as a line of its own at most every interval_s (and the last one at `close()`)."""

    def __init__(self, stream=None, interval_s: float = LOG_INTERVAL_S):
        self.stream = stream if stream is not None else sys.stderr
        self.terminal = is_terminal(self.stream)
        self.interval_s = interval_s
        self._last_print = -float("inf")
        self._pending: str | None = None
        self._drawn = False

    def update(self, text: str) -> None:
        if self.terminal:
            self.stream.write("\r" + text)
            self._drawn = True
        else:
            now = time.monotonic()
            if now - self._last_print < self.interval_s:
                self._pending = text
                return
            self.stream.write(text + "\n")
            self._last_print, self._pending = now, None
        self.stream.flush()

    def close(self) -> None:
        if self.terminal and self._drawn:
            self.stream.write("\n")
        elif self._pending is not None:
            self.stream.write(self._pending + "\n")
            self._pending = None
        self.stream.flush()
