"""train-digits with its images rendered on workers (--backend local|ray, --workers): the same tiles
bit for bit as rendered in one process, and the same weights; a bad --address refused before any
image. Ray's processes listen on 127.0.0.1 only, with usage stats off (ray_backend)."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
import torch
from baxter2048.vision import sources, train
from baxter2048.vision.training_images import images

torch.set_num_threads(1)


@pytest.fixture(scope="module", autouse=True)
def _ray_shut_down_after():
    yield
    import ray

    ray.shutdown()


def harvest(backend: str, workers: int, cfg: train.TrainConfig):
    """The run's training data and its test views, the images rendered as asked."""
    kind, source, test_source = sources.resolve_source(cfg.source)
    plan = train.image_plan(cfg, kind)
    stream = images(plan, source, test_source, workers=workers, backend=backend)
    try:
        data = train.harvest_training(cfg, plan, stream, train._v.BoardExtractor())
        tests = list(stream)
    finally:
        stream.close()
    return plan, data, tests


def test_training_tiles_are_the_same_bit_for_bit_on_any_backend_and_worker_count():
    # auto: the reality mix (drawn worlds, screens through drawn optics), the stylus views and the
    # hand camera's test views: every kind of image a run renders
    cfg = train.TrainConfig(seed=3, tiles=96, source="auto", test_images=3, progress=False)
    plan, here, here_tests = harvest("local", 1, cfg)
    assert plan.kind == "reality" and plan.train == 6 and plan.stylus == 2 and plan.test == 3
    assert len(here.train.tiles) > 6 * 16 and here.stats["stylus_views"] == 2
    for backend, workers in (("local", 2), ("ray", 2)):
        _, other, other_tests = harvest(backend, workers, cfg)
        for name in ("train", "val", "tiles"):
            a, b = getattr(here, name), getattr(other, name)
            for field in ("tiles", "labels", "image_ids"):
                np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=f"{backend} {name}")
                assert getattr(a, field).dtype == getattr(b, field).dtype
        assert other.stats == here.stats
        assert len(other_tests) == len(here_tests) == 3
        for v, w in zip(here_tests, other_tests):
            np.testing.assert_array_equal(v.image_bgr, w.image_bgr)
            np.testing.assert_array_equal(v.board, w.board)


def run_cli(tmp_path, name: str, *extra: str) -> tuple[dict, dict]:
    parser = argparse.ArgumentParser()
    train.add_arguments(parser)
    out = tmp_path / f"{name}.pt"
    args = parser.parse_args(["--tiles", "48", "--epochs", "1", "--test-images", "2", "--source", "screen", "--seed",
                              "5", "--out", str(out), "--report-dir", str(tmp_path / name), "--no-progress", *extra])
    assert train.run(args) == 0
    saved = torch.load(out, map_location="cpu", weights_only=False)
    report = json.loads((tmp_path / name / "report.json").read_text())
    return saved, report


def test_weights_trained_from_images_rendered_on_ray_are_the_ones_rendered_here(tmp_path):
    here, here_report = run_cli(tmp_path, "here")
    there, there_report = run_cli(tmp_path, "ray", "--backend", "ray", "--workers", "2")
    assert here["state_dict"].keys() == there["state_dict"].keys()
    for k, v in here["state_dict"].items():
        assert torch.equal(v, there["state_dict"][k]), k

    def untimed(report: dict) -> dict:
        return {k: v for k, v in report.items() if not k.endswith("_seconds")}

    assert untimed(here_report) == untimed(there_report)


def test_address_without_ray_backend_and_bad_workers_are_refused(capsys):
    parser = argparse.ArgumentParser()
    train.add_arguments(parser)
    assert train.run(parser.parse_args(["--address", "127.0.0.1:1"])) == 2
    assert "add --backend ray" in capsys.readouterr().err
    assert train.run(parser.parse_args(["--workers", "0"])) == 2
    assert "--workers must be at least 1" in capsys.readouterr().err
