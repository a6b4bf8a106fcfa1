"""The reader at the robot's viewing pose under a level of the reality distribution, and its latency.

`viewing_pose` (vision.viewing_pose.measure): over 200 boards of random play with tiles up to 4096
(40 with --quick), each rendered at sim.VIEWING_Q and seen through its own draw of the level's camera
and light, the fractions of tiles read right, of boards read confidently and of boards found, by the
reader alone (no game rules); the same boards as rendered (the `ideal` world, what the robot
believes) are the baseline measured in the same run, and `--baseline-weights` adds another model's
figures on the same images.

Latency: `vision.read_board` (C++ extraction + MLP, CPU, batch of one) on hand-camera renders at the
viewing pose (640 x 400), at the camera's native 1280 x 800, and on a web2048 screenshot; the C++
extractor alone (benchmarks/cpp/bench_vision); and, as the baseline measured in the same run, the
same tile cut + normalisation written with numpy and Pillow (the way it would be done without the C++
core), against the C++ `extract_at`. Medians of thread CPU time per call (the figure means the same
on a shared machine) and of wall time."""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import time

import numpy as np
import torch
from baxter2048 import vision
from baxter2048.vision.hand_camera import HAND_CAMERA, HandCameraSource
from baxter2048.vision.screen_camera import render_screen
from baxter2048.vision.viewing_pose import measure
from baxter2048.vision.views import random_board
from PIL import Image

HERE = pathlib.Path(__file__).resolve().parent
WEB = HERE.parent.parent / "shared" / "reference" / "web2048" / "0013.png"


def _median_ms(fn, repeats: int) -> tuple[float, float]:
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.thread_time(), time.perf_counter()
        fn()
        cpu.append(time.thread_time() - c0)
        wall.append(time.perf_counter() - w0)
    return 1e3 * float(np.median(cpu)), 1e3 * float(np.median(wall))


def numpy_tiles(image_bgr: np.ndarray, corners: np.ndarray, padding: float, size: int = 256) -> np.ndarray:
    """The extractor's tile cut + adaptive Gaussian normalisation in numpy/Pillow (baseline only)."""
    grey = (image_bgr.astype(np.float32) @ np.array([0.114, 0.587, 0.299], np.float32)).astype(np.uint8)
    square = np.array([[0, 0], [size, 0], [size, size], [0, size]], np.float64)
    h = vision.perspective_transform(square, corners)  # canonical -> image: what Pillow wants
    coeffs = (h / h[2, 2]).ravel()[:8]
    canonical = Image.fromarray(grey).transform((size, size), Image.PERSPECTIVE, coeffs, Image.BILINEAR)
    cell = (1 - 5 * padding) / 4
    pitch = (1 - padding) / 4
    margin = 0.04 * cell
    side = round((cell - 2 * margin) * size)
    x = np.arange(-18, 19, dtype=np.float32)
    g = np.exp(-(x**2) / (2 * 6.0**2))
    g /= g.sum()
    out = np.empty((16, 1024), np.float32)
    for r in range(4):
        for c in range(4):
            x0 = round((padding + c * pitch + margin) * size)
            y0 = round((padding + r * pitch + margin) * size)
            t = np.asarray(canonical.crop((x0, y0, x0 + side, y0 + side)).resize((32, 32), Image.BOX), np.float32)
            p = np.pad(t, 18, mode="reflect")
            blur = np.apply_along_axis(lambda v: np.convolve(v, g, "valid"), 0, p)
            blur = np.apply_along_axis(lambda v: np.convolve(v, g, "valid"), 1, blur)
            d = t - blur
            out[4 * r + c] = np.clip(d / (max(float(np.sqrt((d**2).mean())), 6.0) * 4.0), -1, 1).ravel()
    return out


def _camera_images() -> dict[str, np.ndarray]:
    source = HandCameraSource()
    rng = np.random.default_rng([2024, 0])
    board = random_board(rng)
    screen, _ = render_screen(board, rng)
    source.world.set_screen_texture(np.ascontiguousarray(screen))
    source.world.set_qpos(source.q_view)
    out = {}
    for w, h in ((640, 400), (1280, 800)):
        out[f"camera_{w}x{h}"] = np.ascontiguousarray(source.world.render(HAND_CAMERA, w, h)[..., ::-1])
    return out


def run_benchmark(quick: bool = False, reality: str = "nominal", seed: int = 0, boards: int | None = None,
                  baseline_weights: str | None = None) -> dict:
    torch.set_num_threads(1)
    repeats = 30 if quick else 200
    boards = boards if boards is not None else (40 if quick else 200)
    res: dict = {"repeats": repeats, "torch_threads": 1}
    baseline = vision.BoardReader(baseline_weights) if baseline_weights else None
    res["viewing_pose"] = measure(vision.BoardReader(), reality, boards, seed, baseline)
    if baseline_weights:
        res["viewing_pose"]["baseline_weights_file"] = str(baseline_weights)
    res.update(_latency(repeats))
    return res


def _latency(repeats: int) -> dict:
    images = _camera_images()
    if WEB.exists():
        images["screenshot_528x741"] = vision.load_bgr(str(WEB))
    reader = vision.BoardReader()
    ex = reader.extractor
    res: dict = {}
    for name, image in images.items():
        r = reader.read(image)
        if not r.found:
            raise RuntimeError(f"bench_vision: no board in {name}: {r.reason}")
        res[f"read_board_cpu_ms_{name}"], res[f"read_board_wall_ms_{name}"] = _median_ms(
            lambda image=image: reader.read(image), repeats
        )
        corners = r.corners.astype(np.float64)
        cxx, _ = _median_ms(lambda image=image, corners=corners: ex.extract_at(image, corners), repeats)
        npy, _ = _median_ms(
            lambda image=image, corners=corners: numpy_tiles(image, corners, ex.padding), max(5, repeats // 10)
        )
        res[f"tiles_cxx_ms_{name}"] = cxx
        res[f"tiles_numpy_baseline_ms_{name}"] = npy
        res[f"tiles_speedup_{name}"] = npy / cxx
    tiles, cells = np.zeros((16, 1024), np.float32), np.zeros((16, 32, 32), np.uint8)
    res["mlp_cpu_ms"], res["mlp_wall_ms"] = _median_ms(lambda: reader.classify_tiles(tiles, cells), repeats)
    binary = HERE.parent / "build" / "benchmarks" / "bench_vision"
    if binary.exists():
        out = subprocess.run([str(binary), str(repeats)], capture_output=True, text=True, check=True).stdout
        res["cpp"] = json.loads(out)
    return res


def _figures(r: dict) -> str:
    return (f"tiles right {r['tiles_right']:.4%}, boards confident {r['boards_confident']:.2%}, "
            f"found {r['boards_found']:.2%}, confident errors {r['confident_errors']}")


def format_result(res: dict) -> str:
    lines = []
    if "viewing_pose" in res:
        vp = res["viewing_pose"]
        lines.append(f"viewing pose, reality {vp['level']} (seed {vp['seed']}, {vp['boards']} boards): {_figures(vp)}")
        lines.append(f"  the same boards at ideal (baseline): {_figures(vp['ideal_baseline'])}")
        if "baseline_weights" in vp:
            lines.append(f"  {vp['baseline_weights_file']} (baseline): {_figures(vp['baseline_weights'])}")
    lines.append(f"read_board (extraction + MLP, batch of one, 1 thread), median of {res['repeats']} calls:")
    for key, value in res.items():
        if key.startswith("read_board_cpu_ms_"):
            name = key[len("read_board_cpu_ms_") :]
            lines.append(
                f"  {name:20s} {value:6.2f} ms CPU ({res['read_board_wall_ms_' + name]:.2f} ms wall); "
                f"tile cut C++ {res['tiles_cxx_ms_' + name]:.2f} ms vs numpy/Pillow "
                f"{res['tiles_numpy_baseline_ms_' + name]:.2f} ms ({res['tiles_speedup_' + name]:.0f}x)"
            )
    lines.append(f"  MLP alone (16 tiles)  {res['mlp_cpu_ms']:.3f} ms CPU")
    if "cpp" in res:
        lines.append("C++ extractor (bench_vision): " + json.dumps(res["cpp"]))
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reality", choices=["ideal", "nominal", "hard"], default="nominal")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--boards", type=int, default=None, help="boards at the viewing pose (200; --quick 40)")
    parser.add_argument("--baseline-weights", default=None, help="another model's figures on the same images")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--json", metavar="PATH")
    a = parser.parse_args()
    r = run_benchmark(a.quick, a.reality, a.seed, a.boards, a.baseline_weights)
    print(format_result(r))
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(r, indent=1))
