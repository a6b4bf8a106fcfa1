"""Gymnasium throughput of "baxter2048/Game2048-v0" with random actions: the native vector environment
(`gym.make_vec(..., vectorization_mode="vector_entry_point")`, every game stepped in one C++ call)
against Gymnasium's SyncVectorEnv of the same environment, both at the same number of games and
measured in one run (CPU seconds of this process, so that the figures mean the same on a shared
machine). Actions come from each vector environment's own action_space.sample()."""

from __future__ import annotations

import json
import sys
import time

NUM_ENVS = 1024


def _steps_per_cpu_s(envs, min_seconds: float) -> float:
    """Environment steps (games x vector steps) per CPU second, after a warm-up step."""
    envs.reset(seed=0)
    envs.step(envs.action_space.sample())
    steps, t0 = 0, time.process_time()
    while True:
        for _ in range(8):
            envs.step(envs.action_space.sample())
        steps += 8 * envs.num_envs
        dt = time.process_time() - t0
        if dt >= min_seconds:
            return steps / dt


def run_benchmark(quick: bool = False, num_envs: int = NUM_ENVS) -> dict:
    import baxter2048
    import gymnasium as gym

    gym.register_envs(baxter2048)
    seconds = 0.3 if quick else 1.0
    native = gym.make_vec("baxter2048/Game2048-v0", num_envs=num_envs, vectorization_mode="vector_entry_point")
    sync = gym.make_vec("baxter2048/Game2048-v0", num_envs=num_envs, vectorization_mode="sync")
    native_rate = _steps_per_cpu_s(native, seconds)
    sync_rate = _steps_per_cpu_s(sync, seconds)
    native.close()
    sync.close()
    return {
        "num_envs": num_envs,
        "vector_entry_point_steps_per_s": native_rate,
        "sync_vector_env_steps_per_s": sync_rate,
        "speedup_vs_sync_vector_env": native_rate / sync_rate,
    }


def format_result(r: dict) -> str:
    return "\n".join([
        f"Game2048-v0, {r['num_envs']} games, random actions",
        f"make_vec(vector_entry_point)   {r['vector_entry_point_steps_per_s'] / 1e6:8.2f} M steps/s   (target >= 5)",
        f"SyncVectorEnv                  {r['sync_vector_env_steps_per_s'] / 1e3:8.1f} k steps/s",
        f"  ratio native / SyncVectorEnv {r['speedup_vs_sync_vector_env']:8.0f}x   (target >= 100)",
    ])


if __name__ == "__main__":
    res = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(res))
    print(json.dumps(res))
