"""Training the tile MLP, and the `baxter2048 train-digits` command (`--evaluate WEIGHTS` measures
every figure of MODELS.md instead).

Training images come from the chosen source (sources.resolve_source) with seeds derived from --seed;
tiles are harvested with augmentation and outliers (harvest), a held-out split of the images validates
each epoch (the best epoch is kept), and images from unseen seeds (--seed + TEST_SEED_OFFSET) test it.
The images are rendered here or on workers (--backend, --workers: training_images); the tiles are
the same either way.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from baxter2048 import _core
from baxter2048.vision.confusion import accuracy_table, save_confusion_png
from baxter2048.vision.evaluation import evaluate_all, evaluate_views, summary
from baxter2048.vision.hand_camera import HandCameraSource
from baxter2048.vision.harvest import OUTLIER, TileSet, harvest_stylus_views, harvest_tiles
from baxter2048.vision.sources import KINDS, resolve_source
from baxter2048.vision.tile_model import (
    CONFIDENCE_THRESHOLD,
    DEFAULT_WEIGHTS,
    TileMLP,
    load_model,
    predict,
    save_checkpoint,
)
from baxter2048.vision.training_images import ImagePlan, images
from baxter2048.vision.views import TEST_SEED_OFFSET, progress_bar

_v = _core.vision


@dataclass
class TrainConfig:
    seed: int = 0
    tiles: int = 14_000  # camera tiles before augmentation (the paper: 14,034)
    augment: int = 5  # jittered copies per image (the paper: x6 in all, 84,204 tiles)
    outliers: float = 3.0  # occluder/glare images per view
    stylus_fraction: float = 0.25  # extra views with the real stylus over the top row, per view
    epochs: int = 20
    batch: int = 256
    lr: float = 1e-3
    validation_fraction: float = 0.1
    test_images: int = 250  # held-out images from unseen seeds
    source: str = "auto"  # camera (MuJoCo hand camera), screen (display + homography), mixed, auto
    threads: int = 1
    progress: bool = True
    workers: int = 1  # processes (local) or Ray actors (ray) rendering the images
    backend: str = "local"
    address: str | None = None


def _loss(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    known = labels >= 0
    loss = logits.new_zeros(())
    if known.any():
        loss = loss + F.cross_entropy(logits[known], labels[known], reduction="sum")
    if (~known).any():
        # Outlier exposure: cross-entropy toward the uniform distribution.
        loss = loss + (-F.log_softmax(logits[~known], dim=1).mean(dim=1)).sum()
    return loss / len(labels)


def fit(train: TileSet, val: TileSet, cfg: TrainConfig) -> tuple[TileMLP, list[dict]]:
    torch.manual_seed(cfg.seed)
    model = TileMLP()
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    steps = cfg.epochs * math.ceil(len(train.tiles) / cfg.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=cfg.lr, total_steps=max(steps, 1))
    x = torch.from_numpy(train.tiles)
    y = torch.from_numpy(train.labels)
    gen = torch.Generator().manual_seed(cfg.seed)
    history, best, best_state = [], -1.0, None
    bar = progress_bar(steps, "train", cfg.progress)
    for epoch in range(cfg.epochs):
        model.train()
        order = torch.randperm(len(x), generator=gen)
        total = 0.0
        for i in range(0, len(x), cfg.batch):
            b = order[i : i + cfg.batch]
            loss = _loss(model(x[b]), y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss.detach()) * len(b)
            bar.update(1)
        model.eval()
        known = val.labels >= 0
        k, c = predict(model, val.tiles[known])
        acc = float((k == val.labels[known]).mean()) if known.any() else float("nan")
        history.append({"epoch": epoch + 1, "loss": total / len(x), "val_tile_accuracy": acc})
        bar.set_postfix(loss=f"{total / len(x):.4f}", val=f"{acc:.5f}")
        if acc >= best:
            best, best_state = acc, {n: t.clone() for n, t in model.state_dict().items()}
    bar.close()
    if best_state is not None:
        model.load_state_dict(best_state)
    model.eval()
    return model, history


@dataclass
class TrainingData:
    train: TileSet
    val: TileSet
    stats: dict   # the harvest's counts
    tiles: TileSet  # every harvested tile of the training views (train and val)


def harvest_training(cfg: TrainConfig, plan: ImagePlan, stream, extractor) -> TrainingData:
    """The training and validation tiles of the plan's training and stylus views, taken from
    `stream` in the plan's order (training_images.images)."""
    rng = np.random.default_rng([cfg.seed, 7])
    bar = progress_bar(plan.train, f"render+extract ({plan.kind})", cfg.progress)
    tiles, stats = harvest_tiles(itertools.islice(stream, plan.train), extractor, rng, cfg.augment, cfg.outliers,
                                 progress=bar)
    bar.close()
    if plan.stylus:
        bar = progress_bar(plan.stylus, "stylus views", cfg.progress)
        st_tiles, st_labels = harvest_stylus_views(itertools.islice(stream, plan.stylus), extractor, rng, bar)
        bar.close()
        stats["stylus_views"] = plan.stylus
        stats["stylus_outlier_tiles"] = int((st_labels == OUTLIER).sum())
    n_val = max(1, int(round(cfg.validation_fraction * plan.train)))
    is_val = tiles.image_ids >= plan.train - n_val
    train_set = TileSet(tiles.tiles[~is_val], tiles.labels[~is_val], tiles.image_ids[~is_val])
    if plan.stylus:
        train_set = TileSet(
            np.concatenate([train_set.tiles, st_tiles]),
            np.concatenate([train_set.labels, st_labels]),
            np.concatenate([train_set.image_ids, np.full(len(st_labels), -1)]),
        )
    val_set = TileSet(tiles.tiles[is_val], tiles.labels[is_val], tiles.image_ids[is_val])
    return TrainingData(train_set, val_set, stats, tiles)


def image_plan(cfg: TrainConfig, kind: str) -> ImagePlan:
    n_images = math.ceil(cfg.tiles / 16)
    n_stylus = int(round(cfg.stylus_fraction * n_images)) if kind != "screen" else 0
    return ImagePlan(cfg.source, kind, cfg.seed, n_images, n_stylus, cfg.test_images)


def train(cfg: TrainConfig, out: Path, report_dir: Path) -> dict:
    torch.set_num_threads(cfg.threads)
    started = time.time()
    kind, source, test_source = resolve_source(cfg.source)
    extractor = _v.BoardExtractor()
    plan = image_plan(cfg, kind)
    stream = images(plan, source, test_source, workers=cfg.workers, backend=cfg.backend, address=cfg.address)
    try:
        return _train(cfg, out, report_dir, plan, stream, extractor, test_source, started)
    finally:
        stream.close()  # the workers stop, whatever happened


def _train(cfg, out, report_dir, plan, stream, extractor, test_source, started) -> dict:
    kind = plan.kind
    data = harvest_training(cfg, plan, stream, extractor)
    tiles, stats, train_set, val_set = data.tiles, data.stats, data.train, data.val
    data_seconds = time.time() - started
    model, history = fit(train_set, val_set, cfg)
    train_seconds = time.time() - started - data_seconds
    bar = progress_bar(plan.test, "test render", cfg.progress)
    test = evaluate_views(model, extractor, _counted(itertools.islice(stream, plan.test), bar), CONFIDENCE_THRESHOLD)
    bar.close()
    meta = {
        "seed": cfg.seed,
        "source": kind,
        "test_source": "camera" if isinstance(test_source, HandCameraSource) else "screen",
        "tiles_camera": int((tiles.labels >= 0).sum() // (cfg.augment + 1)),
        "tiles_train": int(len(train_set.tiles)),
        "tiles_val": int(len(val_set.tiles)),
        "outlier_tiles": stats["outlier_tiles"],
        "harvest": stats,
        "epochs": cfg.epochs,
        "history": history,
        "test_seed": cfg.seed + TEST_SEED_OFFSET,
        "test": {k: v for k, v in test.items() if k != "confusion"},
        "data_seconds": round(data_seconds, 1),
        "train_seconds": round(train_seconds, 1),
        "total_seconds": round(time.time() - started, 1),
        "torch_threads": cfg.threads,
    }
    save_checkpoint(model, out, meta)
    report_dir.mkdir(parents=True, exist_ok=True)
    save_confusion_png(
        test["confusion"],
        report_dir / "confusion_test.png",
        f"held-out {kind} images (seed {cfg.seed + TEST_SEED_OFFSET})",
    )
    (report_dir / "accuracy_test.md").write_text(accuracy_table(test["confusion"]) + "\n")
    (report_dir / "report.json").write_text(json.dumps({**meta, "confusion_test": test["confusion"]}, indent=1))
    return meta


def _counted(items, bar):
    for x in items:
        yield x
        bar.update(1)


# ---------------------------------------------------------------------------------------------
# the `baxter2048 train-digits` command
# ---------------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = TrainConfig()
    parser.add_argument("--seed", type=int, default=d.seed, help="seed of boards, poses, augmentation, init")
    parser.add_argument("--tiles", type=int, default=d.tiles, help="camera tiles to render before augmentation")
    parser.add_argument("--augment", type=int, default=d.augment, help="jittered copies per camera image")
    parser.add_argument("--epochs", type=int, default=d.epochs)
    parser.add_argument("--test-images", type=int, default=d.test_images, help="held-out images (unseen seeds)")
    parser.add_argument(
        "--source",
        choices=["auto", *KINDS],
        default=d.source,
        help="camera: MuJoCo hand camera; screen: display image + random homography; mixed: 3/4 camera, "
        "1/4 screen; reality: both, most of them in the world of a drawn nominal or hard reality (see "
        "vision.sources); auto: reality for training and camera for testing when the world renders",
    )
    parser.add_argument("--out", default=str(DEFAULT_WEIGHTS), help="weights file")
    parser.add_argument("--report-dir", default="runs/digits", help="confusion matrix PNG, tables, report.json")
    parser.add_argument("--json", default=None, metavar="PATH", help="write the figures as JSON")
    parser.add_argument("--threads", type=int, default=d.threads, help="torch threads (1: the machine is shared)")
    parser.add_argument("--workers", type=int, default=d.workers,
                        help="processes (local) or Ray actors (ray) rendering the images (the tiles are the same "
                        "for any number)")
    parser.add_argument("--backend", choices=("local", "ray"), default=d.backend,
                        help="where the images are rendered: local processes, or a Ray cluster "
                        "(pip install 'baxter2048[ray]')")
    parser.add_argument("--address", metavar="ADDR", default=None,
                        help="--backend ray: the cluster's address (auto, or HOST:PORT; default: a Ray runtime of "
                        "this machine's own)")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument(
        "--evaluate",
        metavar="WEIGHTS",
        default=None,
        help="do not train: measure every figure (held-out camera images, web2048, robustness) of WEIGHTS",
    )
    parser.add_argument("--robustness-images", type=int, default=40, help="images per robustness case")
    parser.add_argument("--viewing-boards", type=int, default=200,
                        help="boards per reality level at the viewing pose (--evaluate; 0: none)")


def _evaluate(args) -> int:
    torch.set_num_threads(args.threads)
    model, meta = load_model(args.evaluate)
    started = time.time()
    res = evaluate_all(
        model,
        args.seed,
        CONFIDENCE_THRESHOLD,
        args.test_images,
        Path(args.report_dir),
        not args.no_progress,
        args.robustness_images,
        args.viewing_boards,
    )
    res["seconds"] = round(time.time() - started, 1)
    res["weights"] = str(args.evaluate)
    res["trained_seed"] = meta.get("seed")
    print(summary(res))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1))
    return 0


def _check_backend(args) -> int:
    """--workers, --backend and --address checked (and a Ray cluster joined) before any image; the
    workers the run will use."""
    from baxter2048.evaluate import executor

    if args.address is not None and args.backend != "ray":
        raise ValueError("--address is the Ray cluster's: add --backend ray")
    executor.check_backend(args.backend)
    workers = executor.check_workers(args.workers, args.backend)
    if args.backend == "ray":
        from baxter2048.evaluate import ray_backend

        ray_backend.connect(args.address)
    return workers


def run(args) -> int:
    if args.evaluate:
        return _evaluate(args)
    if args.tiles < 16:
        print("train-digits: --tiles must be at least 16 (one board)", file=sys.stderr)
        return 2
    try:
        workers = _check_backend(args)
    except (ValueError, TypeError, RuntimeError) as exc:
        print(f"train-digits: error: {exc}", file=sys.stderr)
        return 2
    cfg = TrainConfig(
        seed=args.seed,
        tiles=args.tiles,
        augment=args.augment,
        epochs=args.epochs,
        test_images=args.test_images,
        source=args.source,
        threads=args.threads,
        progress=not args.no_progress,
        workers=workers,
        backend=args.backend,
        address=args.address,
    )
    meta = train(cfg, Path(args.out), Path(args.report_dir))
    t = meta["test"]
    print(
        f"digits MLP ({meta['source']} images, seed {cfg.seed}): {meta['tiles_train']} training tiles, "
        f"{meta['total_seconds']:.0f} s; held-out (seed {meta['test_seed']}): tile accuracy "
        f"{t['tile_accuracy']:.4%}, board-exact {t['board_exact']:.2%}, "
        f"not found {t['not_found']}/{t['images']}, "
        f"confident errors {t['confident_errors']} (threshold {t['threshold']})"
    )
    print(f"weights: {args.out}; report: {args.report_dir}/")
    if args.json:
        Path(args.json).write_text(json.dumps(meta, indent=1))
    return 0
