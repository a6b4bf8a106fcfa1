"""train-dqn --sweep: its SPEC (key=v1,v2;... or JSON), the grid, and a smoke sweep of 2 seeds x 2
learning rates as Ray Tune trials that prints the table and copies the best run's weights."""

from __future__ import annotations

import argparse
import json

import pytest
from baxter2048.policy import sweep, train_cli


@pytest.fixture(scope="module", autouse=True)
def _ray_shut_down_after():
    """The Ray runtime these tests start is kept by the process (ray_backend.connect): not past them."""
    yield
    import ray

    ray.shutdown()


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="baxter2048 train-dqn")
    train_cli.add_arguments(p)
    return p


def test_spec_as_key_values_and_as_json_give_the_same_grid_in_the_options_types():
    text = sweep.parse_spec("seed=0,1; learning-rate=1e-4,3e-4; double-dqn=true", parser())
    js = sweep.parse_spec('{"seed": [0, 1], "learning_rate": [1e-4, 3e-4], "double_dqn": true}', parser())
    assert text == js == {"seed": [0, 1], "learning_rate": [1e-4, 3e-4], "double_dqn": [True]}
    points = sweep.grid(text)
    assert len(points) == 4 and points[1] == {"seed": 0, "learning_rate": 3e-4, "double_dqn": True}
    assert isinstance(points[0]["seed"], int)


@pytest.mark.parametrize("spec, message", [
    ("seeds=0,1", "not a train-dqn option"),
    ("seed", "not key=v1,v2"),
    ("seed=0;seed=1", "given twice"),
    ("loss=mse,l1", "not one of"),
    ("steps=ten", "steps="),
    ("", "empty"),
    ('{"seed": [0', "not a JSON object"),
])
def test_a_bad_spec_is_refused_naming_what(spec, message):
    with pytest.raises(ValueError, match=message):
        sweep.parse_spec(spec, parser())


def test_a_bad_point_is_named_before_any_trial(tmp_path, capsys):
    args = parser().parse_args(["--sweep", "epsilon-end=0.5,2", "--out", str(tmp_path / "dqn.pt")])
    assert train_cli.run(args) == 2
    assert "epsilon_end" in capsys.readouterr().err and not (tmp_path / "sweep" / "tune").exists()


def test_smoke_sweep_of_two_seeds_by_two_rates_prints_the_table_and_keeps_the_best(tmp_path, capsys):
    out = tmp_path / "dqn.pt"
    args = parser().parse_args([
        "--sweep", "seed=0,1;learning-rate=1e-4,3e-4", "--steps", "400", "--learning-starts", "100",
        "--eval-every", "200", "--eval-games", "8", "--checkpoint-every", "400", "--hidden", "32,32",
        "--final-eval-games", "16", "--out", str(out), "--json", str(tmp_path / "sweep.json")])
    assert train_cli.run(args) == 0
    printed = capsys.readouterr().out
    assert "reach target %" in printed and printed.count("256: ") == 4
    summary = json.loads((tmp_path / "sweep.json").read_text())
    rows = summary["trials"]
    assert [(r["seed"], r["learning_rate"]) for r in rows] == [(0, 1e-4), (0, 3e-4), (1, 1e-4), (1, 3e-4)]
    for r in rows:  # each a normal train-dqn run in its own folder
        folder = tmp_path / "sweep" / r["trial"]
        assert (folder / "dqn.pt").exists() and (folder / "log.jsonl").exists()
        assert json.loads((folder / "result.json").read_text())["steps"] == 400
    best = max(rows, key=lambda r: (r["reach_rate"], r["mean_score"]))
    assert summary["best"]["trial"] == best["trial"]
    assert out.read_bytes() == (tmp_path / "sweep" / best["trial"] / "dqn.pt").read_bytes()
