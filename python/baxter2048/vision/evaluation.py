"""Scores of a tile model on views read as at run time (detection, no augmentation), and every
figure of MODELS.md for one model (evaluate_all): held-out hand-camera images, the web2048
screenshots as they are and through camera warps, and robustness."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from baxter2048 import _core
from baxter2048.vision.confusion import accuracy_table, save_confusion_png
from baxter2048.vision.hand_camera import HandCameraSource
from baxter2048.vision.reader import BoardReader, classify_extraction
from baxter2048.vision.reality_camera import RealityHandCameraSource, web2048_optics_views
from baxter2048.vision.robustness import robustness
from baxter2048.vision.screen_camera import WEB2048, web2048_views
from baxter2048.vision.tile_model import CLASS_INDEX, CLASSES, TileMLP, class_indices
from baxter2048.vision.viewing_pose import measure
from baxter2048.vision.views import TEST_SEED_OFFSET, render_views

_v = _core.vision

# The test sets scored tile by tile (each gets a confusion matrix and a per-class table).
TEST_SETS = ("camera_test", "camera_reality", "web2048", "web2048_rgb", "web2048_warped", "web2048_nominal")


def evaluate_views(model: TileMLP, extractor, views, threshold: float, channels: str = "bgr") -> dict:
    """Reads every view as at run time (detection, no augmentation) and scores it; channels="rgb"
    hands the extractor each image with its channels swapped (and says so)."""
    truth, pred, conf, boards_ok, not_found, n = [], [], [], 0, 0, 0
    for view in views:
        n += 1
        image = view.image_bgr[..., ::-1] if channels == "rgb" else view.image_bgr
        e = extractor.extract(np.ascontiguousarray(image), channels)
        if not e.found:
            not_found += 1
            continue
        values, c = classify_extraction(model, e)
        k = class_indices(values)
        t = class_indices(view.board)
        truth.append(t)
        pred.append(k)
        conf.append(c)
        boards_ok += bool((k == t).all())
    return score_predictions(truth, pred, conf, threshold, images=n, not_found=not_found, boards_ok=boards_ok)


def score_predictions(truth, pred, conf, threshold, images, not_found, boards_ok) -> dict:
    t = np.concatenate(truth) if truth else np.zeros(0, np.int64)
    p = np.concatenate(pred) if pred else np.zeros(0, np.int64)
    c = np.concatenate(conf) if conf else np.zeros(0, np.float32)
    wrong = p != t
    confident = c >= threshold
    cm = np.zeros((len(CLASSES), len(CLASSES)), np.int64)
    np.add.at(cm, (t, p), 1)
    found = images - not_found
    large = t >= CLASS_INDEX[4096]
    return {
        "images": images,
        "not_found": not_found,
        "tiles": int(len(t)),
        "tile_accuracy": float((~wrong).mean()) if len(t) else float("nan"),
        "board_exact": boards_ok / found if found else float("nan"),
        "errors": int(wrong.sum()),
        "confident_errors": int((wrong & confident).sum()),
        "confident_error_rate": float((wrong & confident).mean()) if len(t) else float("nan"),
        "uncertain_fraction": float((~confident).mean()) if len(t) else float("nan"),
        "threshold": threshold,
        "large_tiles": int(large.sum()),  # tiles of 4096 and above, and how many of them were read right
        "large_right": int((large & ~wrong).sum()),
        "confusion": cm.tolist(),
    }


def _merge(runs: list[dict], threshold: float) -> dict:
    """One score of several evaluate_views runs (the warped web2048 sets)."""
    cm = np.sum([np.asarray(w["confusion"]) for w in runs], axis=0)
    keys = ("images", "not_found", "tiles", "errors", "confident_errors", "large_tiles", "large_right")
    merged = {k: sum(w[k] for w in runs) for k in keys}
    merged["tile_accuracy"] = 1 - merged["errors"] / max(merged["tiles"], 1)
    merged["board_exact"] = float(np.mean([w["board_exact"] for w in runs]))
    merged["confident_error_rate"] = merged["confident_errors"] / max(merged["tiles"], 1)
    merged["uncertain_fraction"] = float(
        sum(w["uncertain_fraction"] * w["tiles"] for w in runs) / max(merged["tiles"], 1))
    merged["threshold"] = threshold
    merged["confusion"] = cm.tolist()
    return merged


def evaluate_all(
    model: TileMLP,
    seed: int,
    threshold: float,
    test_images: int,
    report_dir: Path | None,
    progress: bool = False,
    robustness_images: int = 40,
    viewing_boards: int = 200,
) -> dict:
    """Every figure of MODELS.md for one model: held-out hand-camera images (seeds seed +
    TEST_SEED_OFFSET) with camera effects and through drawn nominal/hard cameras and lights, the
    web2048 screenshots as they are, channel-swapped, through 3 random camera warps and through the
    nominal camera and light, the viewing pose at nominal and hard (viewing_pose.measure), and
    robustness."""
    ex = _v.BoardExtractor()
    res: dict = {}
    cam = HandCameraSource()
    res["camera_test"] = evaluate_views(
        model, ex, render_views(cam, seed + TEST_SEED_OFFSET, test_images, progress, "test render"), threshold
    )
    res["camera_reality"] = evaluate_views(
        model, ex, render_views(RealityHandCameraSource(cam), seed + TEST_SEED_OFFSET, test_images, progress,
                                "reality render"), threshold
    )
    if (WEB2048 / "labels.json").exists():
        res["web2048"] = evaluate_views(model, ex, web2048_views(), threshold)
        res["web2048_rgb"] = evaluate_views(model, ex, web2048_views(), threshold, channels="rgb")
        warped = [evaluate_views(model, ex, web2048_views(warped=True, seed=s), threshold) for s in range(3)]
        res["web2048_warped"] = _merge(warped, threshold)
        optics = [evaluate_views(model, ex, web2048_optics_views("nominal", seed=s), threshold) for s in range(3)]
        res["web2048_nominal"] = _merge(optics, threshold)
    if viewing_boards:
        reader = BoardReader(model=model, threshold=threshold)
        res["viewing_pose"] = {level: measure(reader, level, viewing_boards, seed) for level in ("nominal", "hard")}
    res["robustness"] = robustness(model, seed, threshold, robustness_images, progress)
    if report_dir is not None:
        report_dir.mkdir(parents=True, exist_ok=True)
        for key in TEST_SETS:
            if key in res:
                save_confusion_png(res[key]["confusion"], report_dir / f"confusion_{key}.png", key)
                (report_dir / f"accuracy_{key}.md").write_text(accuracy_table(res[key]["confusion"]) + "\n")
    return res


def summary(res: dict) -> str:
    lines = []
    for key in TEST_SETS:
        if key in res:
            r = res[key]
            lines.append(
                f"{key:15s} tiles {r['tiles']:5d}  accuracy {r['tile_accuracy']:.4%}  board-exact "
                f"{r['board_exact']:.2%}  not found {r['not_found']}/{r['images']}  confident errors "
                f"{r['confident_errors']} ({r['confident_error_rate']:.4%})  uncertain {r['uncertain_fraction']:.2%}  "
                f"4096+ right {r['large_right']}/{r['large_tiles']}"
            )
    for level, r in res.get("viewing_pose", {}).items():
        lines.append(
            f"viewing pose {level:8s} tiles right {r['tiles_right']:.4%}  boards confident "
            f"{r['boards_confident']:.2%}  found {r['boards_found']:.2%}  confident errors {r['confident_errors']}"
        )
    rb = res.get("robustness", {})
    for key, value in rb.items():
        lines.append(f"robustness {key:8s} {json.dumps(value)}")
    return "\n".join(lines)
