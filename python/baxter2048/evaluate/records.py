"""One game of an evaluation, on the engine or on the robot, as `stats.summarize` reads it and as the
--records JSONL file keeps it (one line a game, appended as the game ends)."""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass


@dataclass
class GameRecord:
    seed: int
    agent: str
    score: int
    moves: int
    max_tile: int
    first_reach: dict[int, int]   # tile -> moves made when it first appeared
    decision_s: float             # seconds the agent spent choosing moves
    robot: dict | None = None     # robot games: the robot's own figures (retries, misreads, failure, worker, ...)

    def to_json(self) -> dict:
        d = asdict(self)
        d["first_reach"] = {str(t): m for t, m in sorted(self.first_reach.items())}
        if self.robot is None:
            del d["robot"]
        return d

    @classmethod
    def from_json(cls, d: dict) -> GameRecord:
        return cls(seed=int(d["seed"]), agent=str(d["agent"]), score=int(d["score"]), moves=int(d["moves"]),
                   max_tile=int(d["max_tile"]), first_reach={int(t): int(m) for t, m in d["first_reach"].items()},
                   decision_s=float(d["decision_s"]), robot=d.get("robot"))


def read_records(path: str | None) -> list[GameRecord]:
    """The records in a JSONL file; none when there is no path or no file yet."""
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        return [GameRecord.from_json(json.loads(line)) for line in f if line.strip()]


class RecordSink:
    """Appends each record to a JSONL file as it comes (nothing without a path), flushed: an
    interrupted evaluation keeps every game it finished."""

    def __init__(self, path: str | None):
        self._f = open(path, "a") if path else None

    def write(self, record: GameRecord) -> None:
        if self._f:
            self._f.write(json.dumps(record.to_json()) + "\n")
            self._f.flush()

    def close(self) -> None:
        if self._f:
            self._f.close()
            self._f = None

    def __enter__(self) -> RecordSink:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
