"""An evaluation's games, played through the executor and kept: the seeds already in --records for
this run are taken from it (records.resume), the others played, each finished game appended to
--records and counted as it ends (constant work a game: nothing is re-scanned), and what did not
come back - a seed given up after its workers died, or the games left by Ctrl-C - named."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

from tqdm import tqdm

from baxter2048.evaluate import executor
from baxter2048.evaluate.records import GameRecord, RecordSink, RunKey, resume


@dataclass
class Played:
    records: list[GameRecord]          # sorted by seed: the resumed ones and those played now
    missing: list[int] = field(default_factory=list)  # seeds without a record (given up, or interrupted)
    lost_workers: int = 0
    interrupted: bool = False          # Ctrl-C: the games finished are kept, the others missing
    error: Exception | None = None     # a game raised (executor.GameError): the run stopped there

    def status(self) -> dict:
        """The evaluation JSON's completeness fields."""
        out = {"complete": not self.missing, "missing_seeds": list(self.missing), "lost_workers": self.lost_workers}
        if self.interrupted:
            out["interrupted"] = True
        if self.error is not None:
            out["error"] = str(self.error).split("\n", 1)[0]
        return out

    def raise_error(self, summary: dict) -> None:
        """Re-raises the game's error, if one stopped the run, with the figures so far as its `summary`
        (the CLI writes them: the JSON is written however a run ends)."""
        if self.error is not None:
            self.error.summary = summary
            raise self.error


SEED_MAX = 2**64 - 1  # the engine's seeds are unsigned 64-bit


def _whole(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def check_run(games: int, max_moves: int, seed: int = 0) -> None:
    """The games, max-moves and first seed of an evaluation, checked before any work (ValueError
    saying what and the allowed range)."""
    if not _whole(games) or games < 1:
        raise ValueError(f"--games must be a whole number, at least 1, got {games!r}")
    if not _whole(seed) or seed < 0 or seed + games - 1 > SEED_MAX:
        raise ValueError(f"--seed must be a whole number from 0 to 2**64 - {games} (game i plays seed SEED + i, "
                         f"at most 2**64 - 1), got {seed!r}")
    if not _whole(max_moves) or max_moves < -1:
        raise ValueError(f"--max-moves must be -1 (no limit) or a number of moves, 0 or more, got {max_moves!r}")


def check_agent(name: str):
    """The agent `name` names, made once here before any game: an unknown name, missing or damaged
    weights, or weights that are not finite (NaN: every move would be the first legal one) are an
    error now, not in a worker (ValueError / FileNotFoundError naming the file)."""
    from baxter2048 import policy

    base, _, path = name.partition(":")
    if base == "dqn" and path and os.path.isfile(path):
        _check_torch_file(path)
    return policy.make_agent(name)  # a DQN's weights are checked (shapes, finite) as they load


def _check_torch_file(path: str) -> None:
    """A file torch's safe loader reads (ValueError, our words: torch's own suggest an unsafe load)."""
    import torch

    try:
        torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a damaged or foreign file
        raise ValueError(f"cannot read DQN weights {path}: the file is damaged or not a baxter2048 weights file "
                         f"({type(exc).__name__})") from None


def play_recorded(factory: Callable, seeds: list[int], key: RunKey, *, workers: int, records_path: str | None,
                  world_seed: Callable[[int], int | None] = lambda s: None, backend: str = "local",
                  address: str | None = None, chunk: int = 1, desc: str = "evaluate", progress: bool = True,
                  start_method: str = "fork", inline: bool = False,
                  resumed: dict[int, GameRecord] | None = None) -> Played:
    """Every seed's record: those in `resumed` (default: read from records_path for `key`) and the
    others played with `factory` (executor.run_games), each appended to records_path as it ends."""
    if resumed is None:
        resumed = resume(records_path, key, seeds, world_seed)
    todo = [s for s in seeds if s not in resumed]
    got: dict[int, GameRecord] = dict(resumed)
    bar = tqdm(total=len(seeds), initial=len(resumed), desc=desc, unit="game", disable=not progress,
               file=sys.stderr)
    best = max((r.max_tile for r in resumed.values()), default=0)
    played = Played([])
    with RecordSink(records_path) as sink:
        def done(seed: int, record: dict) -> None:
            nonlocal best
            r = GameRecord.from_json(record)
            r.made_by = key.made_by(world_seed(seed))
            got[seed] = r
            sink.write(r)
            best = max(best, r.max_tile)
            bar.update()
            bar.set_postfix(best=best, refresh=False)

        try:
            if todo:
                out = executor.run_games(factory, todo, workers=workers, on_result=done, backend=backend,
                                         address=address, chunk=chunk, inline=inline,
                                         **({"start_method": start_method} if backend == "local" else {}))
                played.lost_workers = out.lost_workers
        except executor.GameError as exc:
            played.error = exc
        except KeyboardInterrupt:
            played.interrupted = True
            print(f"\ninterrupted: {len(got)} of {len(seeds)} games kept"
                  + (f" in {records_path}" if records_path else ""), file=sys.stderr)
    bar.close()
    played.records = [got[s] for s in sorted(got)]
    played.missing = sorted(set(seeds) - got.keys())
    if played.missing and not played.interrupted and played.error is None:
        print(f"warning: {len(played.missing)} games never came back from their workers: seeds "
              f"{', '.join(map(str, played.missing[:20]))}{' ...' if len(played.missing) > 20 else ''}",
              file=sys.stderr)
    return played
