"""executor.map_in_order on the local pool: every item once, in item order, never more than the window
ahead of the caller, a worker's death costing nothing, and a caller that stops listening stopping
the workers."""

from __future__ import annotations

import functools
import os
import signal
import time
from pathlib import Path

import pytest
from baxter2048.evaluate import executor


def marking_player(root: str, die_at: int | None = None):
    """play(i) -> (i, pid), leaving a file named i in root as it starts; the first worker to play
    `die_at` kills itself there (a file says it has)."""
    def play(i: int):
        Path(root, str(i)).touch()
        if i == die_at and not Path(root, "died").exists():
            Path(root, "died").touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return i, os.getpid()

    return play


def started(root: Path) -> set[int]:
    return {int(p.name) for p in root.iterdir() if p.name.isdigit()}


def test_items_come_in_order_and_never_more_than_the_window_ahead(tmp_path):
    window = 3
    got = []
    for i, (item, pid) in enumerate(executor.map_in_order(functools.partial(marking_player, str(tmp_path)), 12,
                                                          workers=2, window=window)):
        got.append((item, pid))
        # item i taken: the window let out items below i + 1 + window at most
        assert max(started(tmp_path)) < i + 1 + window
        time.sleep(0.05)  # a slow caller: the workers would race ahead without the window
    assert [g[0] for g in got] == list(range(12))
    assert len({g[1] for g in got}) == 2  # both workers played, each many items
    assert os.getpid() not in {g[1] for g in got}


def test_a_worker_that_dies_loses_no_item(tmp_path, capsys):
    items = [i for i, _ in executor.map_in_order(functools.partial(marking_player, str(tmp_path), 5), 10, workers=2)]
    assert items == list(range(10))
    assert "died (signal SIGKILL)" in capsys.readouterr().err


def test_a_caller_that_stops_listening_stops_the_workers(tmp_path):
    stream = executor.map_in_order(functools.partial(marking_player, str(tmp_path)), 1000, workers=2, window=2)
    pids = {next(stream)[1], next(stream)[1]}
    t0 = time.monotonic()
    stream.close()
    assert time.monotonic() - t0 < 10
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert len(started(tmp_path)) < 10


def test_one_local_worker_plays_here():
    assert list(executor.map_in_order(_pid_player, 3, workers=1)) == [(i, os.getpid()) for i in range(3)]


def _pid_player():
    return lambda i: (i, os.getpid())


def test_an_item_that_raises_is_the_callers_error():
    with pytest.raises(executor.GameError, match="item 2 failed"):
        list(executor.map_in_order(_raising_player, 5, workers=2))


def _raising_player():
    def play(i):
        if i == 2:
            raise ValueError("item 2 failed")
        return i

    return play
