"""`bench ray` counts the CPU of every process a command starts (Ray's services and workers are its
grandchildren), and compares the commands' JSONs with their timing and worker fields left out."""

import sys

from baxter2048 import bench

SPIN = "import time\nt = time.process_time()\nwhile time.process_time() - t < 1.0:\n    pass\n"


def test_the_cpu_of_a_commands_grandchild_is_counted():
    ray = bench.load("ray")
    child = f"import subprocess, sys; subprocess.run([sys.executable, '-c', {SPIN!r}])"
    res = ray._timed([sys.executable, "-c", child])
    assert res["cpu_s"] >= 0.7, res
    assert res["wall_s"] >= 1.0 and 0.0 <= res["others_share"] <= 1.0 and 0.0 <= res["idle_share"] <= 1.0


def test_only_timing_and_worker_fields_are_left_out_of_the_comparison():
    ray = bench.load("ray")
    a = {"robot": {"reach": {"128": 0.5}, "seconds_per_move": 0.1}, "wall_s": {"robot": 3.0},
         "worker_rss": {"12": {}}, "lost_workers": 0}
    b = {"robot": {"reach": {"128": 0.5}, "seconds_per_move": 0.2}, "wall_s": {"robot": 4.0},
         "worker_rss": {"34": {}}, "lost_workers": 1}
    assert ray._without_timing(a) == ray._without_timing(b)
    b["robot"]["reach"]["128"] = 0.25
    assert ray._without_timing(a) != ray._without_timing(b)
