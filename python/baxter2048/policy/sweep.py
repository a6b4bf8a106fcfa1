"""`baxter2048 train-dqn --sweep SPEC`: a grid over seeds and named train-dqn options, each point a
normal train-dqn run (training, then its final evaluation) in its own folder, run as Ray Tune trials
of one CPU each; a table of the results and the best weights at the end.

SPEC is `key=v1,v2;key2=w1,w2` (keys are train-dqn's DQNConfig options, with - or _) or a JSON object
`{"seed": [0, 1], "learning_rate": [1e-4, 3e-4]}`. Each value is parsed as its option's type.

The trials live under SWEEP = the folder of --out, in sweep/: `sweep/NNN_key=value,.../dqn.pt` (and
its checkpoint, log and curve), Tune's own state in `sweep/tune/`, the table in `sweep/results.json`;
the best trial's weights are copied to --out. A trial is ranked by its final evaluation's reach rate at
its target tile (with --final-eval-games 0: its best validation evaluation's), ties by mean score.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import itertools
import json
import os
import shutil
import sys
from pathlib import Path

from baxter2048.policy.train import DQNConfig

_FIELDS = {f.name: f for f in dataclasses.fields(DQNConfig)}


def parse_spec(text: str, parser: argparse.ArgumentParser | None = None) -> dict[str, list]:
    """SPEC -> {option: [values]} in the order given; each value parsed by the option's train-dqn
    flag when `parser` is given (else kept as written). ValueError naming a bad key or value."""
    text = text.strip()
    if text.startswith("{"):
        try:
            raw = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"--sweep: not a JSON object: {exc}") from None
        if not isinstance(raw, dict):
            raise ValueError("--sweep: a JSON SPEC is an object of option: [values]")
        items = [(k, v if isinstance(v, list) else [v]) for k, v in raw.items()]
    else:
        items = []
        for part in filter(None, (p.strip() for p in text.split(";"))):
            key, sep, values = part.partition("=")
            if not sep or not key.strip() or not values.strip():
                raise ValueError(f"--sweep: {part!r} is not key=v1,v2")
            items.append((key.strip(), [v.strip() for v in values.split(",")]))
    if not items:
        raise ValueError("--sweep: an empty SPEC")
    spec: dict[str, list] = {}
    for key, values in items:
        name = key.replace("-", "_")
        if name not in _FIELDS:
            raise ValueError(f"--sweep: {key!r} is not a train-dqn option (the options: {', '.join(_FIELDS)})")
        if name in spec:
            raise ValueError(f"--sweep: {key!r} is given twice")
        if not values:
            raise ValueError(f"--sweep: {key!r} has no values")
        spec[name] = [_parse_value(parser, name, v) for v in values] if parser else values
    return spec


def _parse_value(parser: argparse.ArgumentParser, name: str, value):
    """`value` as train-dqn's flag for `name` parses it (a JSON number or bool is read as its text)."""
    text = json.dumps(value) if isinstance(value, bool) else str(value)
    action = next(a for a in parser._actions if a.dest == name)
    try:
        parsed = action.type(text) if action.type else text
    except (ValueError, argparse.ArgumentTypeError) as exc:
        raise ValueError(f"--sweep: {name}={value!r}: {exc}") from None
    if action.choices and parsed not in action.choices:
        raise ValueError(f"--sweep: {name}={value!r}: not one of {', '.join(map(str, action.choices))}")
    return parsed


def grid(spec: dict[str, list]) -> list[dict]:
    """Every combination, the last key varying fastest."""
    return [dict(zip(spec, combo)) for combo in itertools.product(*spec.values())]


def trial_name(index: int, point: dict) -> str:
    return f"{index:03d}_" + ",".join(f"{k}={v}" for k, v in point.items())


def score_of(result: dict, target: int) -> tuple[float, float]:
    """(reach rate at the target, mean score): the final evaluation's, else the best validation's."""
    final = result.get("final_evaluation")
    if final:
        reach = final["reach"].get(str(target))
        return (reach["rate"] if reach else 0.0), final["mean_score"]
    evals = result.get("evaluations") or []
    return max(((e["reach"].get(str(target), 0.0), e["mean_score"]) for e in evals), default=(0.0, 0.0))


def _trial(config: dict, train_one) -> None:
    """One Tune trial: the train-dqn run (`train_one(args) -> result`) of the base options with this
    point's values."""
    import torch
    from ray import tune

    config = config["trial"]
    args = argparse.Namespace(**config["base"])
    for k, v in config["point"].items():
        setattr(args, k, v)
    args.out = str(Path(config["folder"]) / "dqn.pt")
    args.json = str(Path(config["folder"]) / "result.json")
    args.no_progress = True
    torch.set_num_threads(args.threads)
    result = train_one(args)
    rate, mean_score = score_of(result, args.target)
    tune.report({"reach_rate": rate, "mean_score": mean_score, "steps": result["steps"],
                 "train_wall_s": result["wall_s"]})


def run_sweep(args: argparse.Namespace, train_one, parser: argparse.ArgumentParser | None = None) -> int:
    """The sweep of `args.sweep` over the train-dqn options `args`; `train_one(args) -> result` is
    train-dqn's own run (a module-level function: each trial's worker imports it)."""
    spec = parse_spec(args.sweep, parser)
    points = grid(spec)
    for point in points:  # a bad combination is named before any trial starts
        options = {f: getattr(args, f) for f in _FIELDS} | point
        try:
            DQNConfig(**options).validate()
        except ValueError as exc:
            raise ValueError(f"--sweep point {point}: {exc}") from None
    out = Path(args.out).resolve()
    folder = out.parent / "sweep"
    folder.mkdir(parents=True, exist_ok=True)
    base = {k: v for k, v in vars(args).items() if not k.startswith("_") and k not in ("sweep", "address")}
    base["resume"] = None
    names = [trial_name(i, p) for i, p in enumerate(points)]
    configs = [{"base": base, "point": p, "folder": str(folder / n)} for p, n in zip(points, names)]

    from baxter2048.evaluate.ray_backend import cluster_cpus, connect, import_ray

    import_ray()
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # Tune's old reporter: verbose=0 prints nothing
    try:
        from ray import tune
    except ImportError as exc:
        raise RuntimeError(f"--sweep needs Ray Tune: pip install 'baxter2048[ray]' ({exc})") from exc

    ray = connect(args.address)
    print(f"sweep: {len(points)} train-dqn runs over {', '.join(spec)} on {cluster_cpus(ray)} CPUs; "
          f"trials in {folder}", file=sys.stderr)
    tuner = tune.Tuner(
        tune.with_resources(tune.with_parameters(_trial, train_one=train_one), {"cpu": 1}),
        param_space={"trial": tune.grid_search(configs)},
        tune_config=tune.TuneConfig(trial_dirname_creator=lambda t: Path(t.config["trial"]["folder"]).name,
                                    reuse_actors=True),  # one worker process (torch imported once) a CPU
        run_config=tune.RunConfig(name="tune", storage_path=str(folder), verbose=0,
                                  failure_config=tune.FailureConfig(max_failures=1)),
    )
    grid_results = tuner.fit()
    rows = table_rows(points, names, folder, args.target)
    errors = [str(r.error) for r in grid_results if r.error]
    print(format_table(rows, list(spec)))
    summary = {"spec": spec, "trials": rows, "best": None}
    done = [r for r in rows if r["reach_rate"] is not None]
    if done:
        best = max(done, key=lambda r: (r["reach_rate"], r["mean_score"]))
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(best["weights"], out)
        summary["best"] = {"trial": best["trial"], "weights": str(out), "from": best["weights"]}
        print(f"best: {best['trial']} (reach {best['target']} {100 * best['reach_rate']:.2f} %); weights: {out}")
    (folder / "results.json").write_text(json.dumps(summary, indent=2))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(summary, indent=2))
    for e in errors:
        print(f"baxter2048 train-dqn --sweep: a trial failed: {e}", file=sys.stderr)
    return 0 if done and not errors else 1


def table_rows(points: list[dict], names: list[str], folder: Path, default_target: int) -> list[dict]:
    """One row a trial, read from its own result.json (a trial that failed has no figures)."""
    rows = []
    for point, name in zip(points, names):
        path = folder / name / "result.json"
        target = point.get("target", default_target)
        row = {"trial": name, **copy.deepcopy(point), "target": target, "steps": None, "train_wall_s": None,
               "reach_rate": None, "mean_score": None, "weights": str(folder / name / "dqn.pt")}
        if path.exists():
            result = json.loads(path.read_text())
            row["reach_rate"], row["mean_score"] = score_of(result, target)
            row["steps"], row["train_wall_s"] = result["steps"], round(result["wall_s"], 1)
        rows.append(row)
    return rows


def format_table(rows: list[dict], keys: list[str]) -> str:
    head = ["trial", *keys, "steps", "train s", "reach target %", "mean score"]
    lines = [[r["trial"][:3], *(str(r[k]) for k in keys),
              "-" if r["steps"] is None else str(r["steps"]),
              "-" if r["train_wall_s"] is None else f"{r['train_wall_s']:.1f}",
              "failed" if r["reach_rate"] is None else f"{r['target']}: {100 * r['reach_rate']:.2f}",
              "-" if r["mean_score"] is None else f"{r['mean_score']:.1f}"] for r in rows]
    widths = [max(len(x) for x in col) for col in zip(head, *lines)]
    return "\n".join("  ".join(x.rjust(w) for x, w in zip(line, widths)) for line in [head, *lines])
