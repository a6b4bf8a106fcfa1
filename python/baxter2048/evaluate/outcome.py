"""What a run of whole games brought back, whichever backend played them (executor's local pool,
ray_backend's actors): the records by seed, the seeds that never came back, the workers lost."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class RunOutcome:
    results: dict[int, dict]      # seed -> the game's JSON-able record (a GameRecord.to_json() dict)
    missing: list[int]            # seeds that never came back (after the retries)
    lost_workers: int             # worker deaths seen (a signal, OOM, a lost node)

    @property
    def complete(self) -> bool:
        return not self.missing

    def take(self, seed: int, record: dict, on_result: Callable[[int, dict], None] | None,
             progress: Callable[[int], None] | None) -> None:
        """Keeps a game's record, once (a game played again after its worker died may come back
        twice), and tells on_result and progress."""
        if seed in self.results:
            return
        self.results[seed] = record
        if on_result is not None:
            on_result(seed, record)
        if progress is not None:
            progress(len(self.results))


def seed_list(seeds: list[int]) -> str:
    """Seeds for a message: all of them up to 8, else the first, the last and how many."""
    return ", ".join(map(str, seeds)) if len(seeds) <= 8 else f"{seeds[0]} .. {seeds[-1]} ({len(seeds)} seeds)"
