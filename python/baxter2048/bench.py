"""`baxter2048 bench NAME`: runs benchmarks/bench_NAME.py (each defines `run_benchmark(quick) -> dict`
and `format_result(dict) -> str`) and prints, or writes, its figures."""

from __future__ import annotations

import importlib.util
import inspect
import json
import sys

from baxter2048 import _paths

BENCH_DIR = _paths.benchmarks_dir()  # beside python/ in a checkout, package data in a wheel


def available() -> list[str]:
    return sorted(p.stem[len("bench_"):] for p in BENCH_DIR.glob("bench_*.py"))


def load(name: str):
    path = BENCH_DIR / f"bench_{name}.py"
    if not path.exists():
        raise ValueError(f"no benchmark {name!r} in {BENCH_DIR}; available: {', '.join(available()) or 'none'}")
    spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(BENCH_DIR))
    spec.loader.exec_module(module)
    return module


def add_arguments(p) -> None:
    p.add_argument("name", nargs="?", default="game", help="game, kinematics, sim, control, vision, dqn, ... or all")
    p.add_argument("--quick", action="store_true", help="shorter measurements")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of any random inputs the benchmark draws (default: the benchmark's own)")
    p.add_argument("--json", metavar="PATH", help="write the figures as JSON")
    p.add_argument("--reality", choices=["ideal", "nominal", "hard"], default=None,
                   help="the reality level of the benchmarks that measure under one (vision, localize)")


def run(args) -> int:
    if not BENCH_DIR.is_dir():
        print(f"bench: {BENCH_DIR} not found (benchmarks run from a source checkout)", file=sys.stderr)
        return 2
    names = available() if args.name == "all" else [args.name]
    results = {}
    for name in names:
        module = load(name)
        accepts = inspect.signature(module.run_benchmark).parameters
        options = {k: v for k, v in (("seed", args.seed), ("reality", args.reality), ("level", args.reality))
                   if k in accepts and v is not None}
        if args.reality is not None and "reality" not in options and "level" not in options and args.name != "all":
            print(f"bench {name}: --reality is not an option of this benchmark", file=sys.stderr)
            return 2
        res = module.run_benchmark(quick=args.quick, **options)
        results[name] = res
        print(f"== {name}")
        print(module.format_result(res) if hasattr(module, "format_result") else json.dumps(res, indent=1))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results[names[0]] if len(names) == 1 else results, f, indent=1)
    return 0
