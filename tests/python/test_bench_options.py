"""`baxter2048 bench NAME` passes --seed and --reality to the benchmarks that take them, and says so
when one does not."""

import argparse

import pytest
from baxter2048 import bench


def _args(*argv):
    p = argparse.ArgumentParser()
    bench.add_arguments(p)
    return p.parse_args(list(argv))


def test_a_reality_level_is_refused_by_a_benchmark_that_has_none(capsys):
    assert bench.run(_args("game", "--reality", "nominal")) == 2
    assert "--reality is not an option" in capsys.readouterr().err


def test_the_reality_level_and_seed_reach_the_benchmark(monkeypatch):
    seen = {}

    class Module:
        @staticmethod
        def run_benchmark(quick=False, reality="nominal", seed=0):
            seen.update(quick=quick, reality=reality, seed=seed)
            return {}

    monkeypatch.setattr(bench, "load", lambda name: Module)
    assert bench.run(_args("vision", "--reality", "hard", "--seed", "7", "--quick")) == 0
    assert seen == {"quick": True, "reality": "hard", "seed": 7}
    seen.clear()
    bench.run(_args("vision"))
    assert seen == {"quick": False, "reality": "nominal", "seed": 0}  # the benchmark's own defaults


def test_an_unknown_level_is_an_argparse_error():
    with pytest.raises(SystemExit):
        _args("vision", "--reality", "extreme")
