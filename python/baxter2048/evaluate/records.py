"""One game of an evaluation, on the engine or on the robot, as `stats.summarize` reads it and as the
--records JSONL file keeps it (one line a game, appended as the game ends).

Every line says what made it (`made_by`: the agent, its weights' hash, max-moves, the robot or the
engine, the reality level and the game's world seed, the fault rate, the code's version), so a rerun
with the same file resumes only its own games (`resume`): a line of another run is refused with what
differs, a seed is counted once, and a torn last line (an interrupted write) is reported and dropped.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path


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
    made_by: dict | None = None   # what made it (RunKey.made_by), as --records keeps it

    def to_json(self) -> dict:
        d = {"seed": self.seed, "agent": self.agent, "score": self.score, "moves": self.moves,
             "max_tile": self.max_tile, "first_reach": {str(t): m for t, m in sorted(self.first_reach.items())},
             "decision_s": self.decision_s}
        if self.robot is not None:
            d["robot"] = self.robot
        if self.made_by is not None:
            d["made_by"] = self.made_by
        return d

    @classmethod
    def from_json(cls, d: dict) -> GameRecord:
        return cls(seed=int(d["seed"]), agent=str(d["agent"]), score=int(d["score"]), moves=int(d["moves"]),
                   max_tile=int(d["max_tile"]), first_reach={int(t): int(m) for t, m in d["first_reach"].items()},
                   decision_s=float(d["decision_s"]), robot=d.get("robot"), made_by=d.get("made_by"))


def weights_sha256(agent: str) -> str | None:
    """The sha256 of the weights a DQN agent name plays with ('dqn': the shipped ones); None for the
    agents without weights (or weights that are not there: loading them will say so)."""
    base, _, path = agent.partition(":")
    if base != "dqn":
        return None
    if not path:
        from baxter2048.policy.network import SHIPPED_WEIGHTS

        path = SHIPPED_WEIGHTS
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


@dataclass(frozen=True)
class RunKey:
    """What makes an evaluation's games: two records of the same seed and key are the same game."""
    agent: str
    weights_sha256: str | None
    max_moves: int
    robot: bool
    reality: str | None   # robot games: the reality level (the world seed is per game)
    faults: float
    code: str             # baxter2048's version

    @classmethod
    def of(cls, agent: str, max_moves: int, robot: bool = False, reality: str | None = None,
           faults: float = 0.0) -> RunKey:
        from baxter2048 import __version__

        return cls(agent, weights_sha256(agent), int(max_moves), bool(robot), reality if robot else None,
                   float(faults), __version__)

    def made_by(self, world_seed: int | None = None) -> dict:
        """The record's `made_by` for the game whose world was drawn from world_seed (robot games)."""
        return {"agent": self.agent, "weights_sha256": self.weights_sha256, "max_moves": self.max_moves,
                "robot": self.robot, "reality": {"level": self.reality, "seed": world_seed} if self.robot else None,
                "faults": self.faults, "code": self.code}

    def describe(self) -> str:
        return (f"agent {self.agent}, max-moves {self.max_moves}, {'robot' if self.robot else 'engine'}"
                + (f", reality {self.reality}, faults {self.faults:g}" if self.robot else ""))


def _differences(theirs: dict, ours: dict) -> list[str]:
    names = {"agent": "agent", "weights_sha256": "weights", "max_moves": "max-moves", "robot": "robot",
             "reality": "reality", "faults": "faults", "code": "baxter2048 version"}
    return [f"{names.get(k, k)} {theirs.get(k)!r} here, {ours.get(k)!r} now" for k in names
            if theirs.get(k) != ours.get(k)]


def resume(path: str | None, key: RunKey, seeds, world_seed=lambda s: None) -> dict[int, GameRecord]:
    """seed -> record of the games of this run (`key`, seeds among `seeds`, game s's world drawn from
    world_seed(s)) already in the records file at `path`: each seed once (its first line). A file with
    a line of another run, or one that is not a record, is refused (ValueError naming the line) and left
    as it is; a torn last line (a record's start without its end) is reported, cut off the file (the next
    line appended starts clean) and its game played again."""
    if not path or not os.path.exists(path):
        return {}
    wanted = set(seeds)
    found: dict[int, GameRecord] = {}
    duplicates = 0
    with open(path, "rb") as f:
        data = f.read()
    lines = data.split(b"\n")
    last_number = max((i for i, raw in enumerate(lines, start=1) if raw.strip()), default=0)
    offset = 0
    for number, raw in enumerate(lines, start=1):
        start, offset = offset, offset + len(raw) + 1
        if not raw.strip():
            continue
        try:
            record = GameRecord.from_json(json.loads(raw))
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            # torn: a write cut short - the file's very end, no newline, the start of one of our lines
            if number == last_number and not data.endswith(b"\n") and raw.lstrip().startswith(b'{"seed"'):
                print(f"warning: records {path}: line {number} is torn (an interrupted write?); it is dropped "
                      "and its game played again", file=sys.stderr)
                with open(path, "r+b") as f:
                    f.truncate(start)
                break
            raise ValueError(f"records {path}: line {number} is not a game record ({type(exc).__name__}: "
                             f"{str(exc)[:120]}); remove that line or use another --records path") from None
        if record.made_by is None:
            raise ValueError(f"records {path}: line {number} does not say what made it (an older baxter2048 "
                             f"wrote it?); use another --records path for this run ({key.describe()})")
        ours = key.made_by(world_seed(record.seed))
        if record.made_by != ours:
            differ = "; ".join(_differences(record.made_by, ours))
            raise ValueError(f"records {path} holds games of another run (line {number}: {differ}): use "
                             "another --records path, or the options that made it to resume that run")
        if record.seed not in wanted:
            continue
        if record.seed in found:
            duplicates += 1
            continue
        found[record.seed] = record
    else:
        if data and not data.endswith(b"\n"):  # a whole last line without its newline: give it one
            with open(path, "ab") as f:
                f.write(b"\n")
    if duplicates:
        print(f"warning: records {path}: {duplicates} seeds recorded more than once; each counted once",
              file=sys.stderr)
    return found


def read_records(path: str | None) -> list[GameRecord]:
    """The records in a JSONL file; none when there is no path or no file yet."""
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        return [GameRecord.from_json(json.loads(line)) for line in f if line.strip()]


def check_output_path(path: str | None, what: str, suffixes: tuple[str, ...] | None = None) -> None:
    """Before any long work: `path` (an option `what`'s value) can be written - not a directory, in a
    directory that exists, openable for writing - and ends with one of `suffixes` if given. ValueError
    saying which; a file the check creates is removed again."""
    if path is None:
        return
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ValueError(f"{what} {path}: the file name must end with {' or '.join(suffixes)}")
    if p.is_dir():
        raise ValueError(f"{what} {path} is a directory; give a file name")
    if not p.parent.is_dir():
        raise ValueError(f"{what} {path}: the directory {p.parent} does not exist")
    existed = p.exists()
    try:
        with open(p, "a"):
            pass
    except OSError as exc:
        raise ValueError(f"{what} {path} cannot be written: {exc.strerror}") from None
    if not existed:
        p.unlink()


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
