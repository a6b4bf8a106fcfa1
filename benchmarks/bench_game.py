"""Game-engine throughput: the C++ benchmark binary's figures, the batched Python call
`game.play_random(n_games, seed)`, and the pure-Python baseline, all measured in one run (CPU seconds
of this process, so that the figures mean the same on a shared machine)."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import pure_python_2048  # noqa: E402


def _cpu_rate(fn, min_seconds: float) -> float:
    """Moves per CPU second of fn() -> moves, repeated until min_seconds have passed."""
    moves, t0 = 0, time.process_time()
    while True:
        moves += fn()
        dt = time.process_time() - t0
        if dt >= min_seconds:
            return moves / dt


def run_benchmark(quick: bool = False) -> dict:
    binary = HERE.parent / "build" / "benchmarks" / "bench_game"
    if not binary.exists():
        raise FileNotFoundError(f"{binary} not found: build the project first (make build)")
    seconds = 0.3 if quick else 1.0
    cpp = json.loads(subprocess.run([str(binary), str(seconds)], check=True, capture_output=True,
                                    text=True).stdout)
    from baxter2048 import game

    seed = [0]

    def batch():
        seed[0] += 200
        return game.play_random(200, seed[0])

    def pure():
        seed[0] += 2
        return pure_python_2048.play_random(2, seed[0])

    batch_rate = _cpu_rate(batch, seconds)
    pure_rate = _cpu_rate(pure, seconds)
    return {
        "slide_moves_per_s": cpp["slide_moves_per_s"],
        "random_game_steps_per_s": cpp["random_game_steps_per_s"],
        "python_batch_steps_per_s": batch_rate,
        "pure_python_steps_per_s": pure_rate,
        "python_batch_speedup_vs_pure_python": batch_rate / pure_rate,
        "cpp_slide_speedup_vs_value_slide": cpp["slide_speedup_vs_baseline"],
    }


def format_result(r: dict) -> str:
    return "\n".join([
        f"slide (random direction, C++)      {r['slide_moves_per_s'] / 1e6:8.1f} M moves/s   (target >= 130)",
        f"random game loop (C++)             {r['random_game_steps_per_s'] / 1e6:8.1f} M steps/s   (target >= 17)",
        f"batched Python call play_random    {r['python_batch_steps_per_s'] / 1e6:8.2f} M steps/s",
        f"pure-Python baseline               {r['pure_python_steps_per_s'] / 1e3:8.1f} k steps/s",
        f"  ratio batched / pure Python      {r['python_batch_speedup_vs_pure_python']:8.0f}x   (target >= 500)",
    ])


if __name__ == "__main__":
    res = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(res))
    print(json.dumps(res))
