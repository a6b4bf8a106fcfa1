"""read_board and the vision bindings: shipped model on the original web game's screenshots and on
hand-camera renders, robustness (no board, cut-off board, occluded tile), bad input, image utilities."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from baxter2048 import vision
from baxter2048.vision.hand_camera import HAND_CAMERA, LOOK_DOWN, HandCameraSource

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def web2048(data_dir):
    d = data_dir / "web2048"
    labels = json.loads((d / "labels.json").read_text())
    meta = json.loads((d / "meta.json").read_text())
    return d, labels, meta


@pytest.fixture(scope="module")
def reader():
    return vision.BoardReader()


def _web_figures(reader, views, channels="bgr"):
    right = total = uncertain = confident_wrong = found = large = large_right = 0
    for v in views:
        image = np.ascontiguousarray(v.image_bgr[..., ::-1]) if channels == "rgb" else v.image_bgr
        r = reader.read(image, channels)
        total += 16
        if not r.found:
            continue
        found += 1
        ok = r.values == v.board
        right += ok.sum()
        uncertain += r.uncertain.sum()
        confident_wrong += (~ok & ~r.uncertain).sum()
        large += (v.board >= 4096).sum()
        large_right += (ok & (v.board >= 4096)).sum()
    return found, right / total, uncertain / total, confident_wrong, large, large_right


def test_reads_the_web_games_screenshots_confidently_in_either_channel_order(web2048, reader):
    from baxter2048.vision.screen_camera import web2048_views

    for channels in ("bgr", "rgb"):
        found, right, uncertain, confident_wrong, large, large_right = _web_figures(reader, web2048_views(), channels)
        assert found == 100
        assert right >= 0.999 and uncertain <= 0.01 and confident_wrong == 0
        assert large == large_right > 40  # every 4096 and 8192 (the screenshots hold no larger tile)


def test_reads_the_web_games_screenshots_through_a_drawn_nominal_camera_and_light(web2048, reader):
    from baxter2048.vision.reality_camera import web2048_optics_views

    found, right, uncertain, confident_wrong, large, large_right = _web_figures(reader, web2048_optics_views("nominal"))
    assert found == 100
    assert right >= 0.999 and uncertain <= 0.01 and confident_wrong == 0 and large == large_right


def test_reads_a_hand_camera_render_exactly():
    try:
        source = HandCameraSource()
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo hand camera here: {exc}")
    rng = np.random.default_rng([12345, 0])  # a seed no training image used
    board = np.array([[0, 2, 4, 8], [16, 32, 64, 128], [256, 512, 1024, 2048], [4096, 0, 2, 0]])
    view = source.view(board, rng)
    r = vision.read_board(view.image_bgr)
    assert r.found, r.reason
    assert np.abs(r.corners - view.corners).max() < 2.0
    np.testing.assert_array_equal(r.values, board)
    assert r.confident


def test_the_hand_camera_is_posed_where_the_source_asks():
    try:
        source = HandCameraSource()
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo hand camera here: {exc}")
    for i in range(5):
        q, _ = source.random_pose(np.random.default_rng([7, i]))
        source.world.set_qpos(q)
        pose = source.world.camera_pose(HAND_CAMERA)
        # The camera looks down at the screen from 8-22 cm, within 8 mm sideways of its centre.
        offset = pose[:3, 3] - source.screen_centre
        assert 0.08 - 1e-6 <= offset[2] <= 0.22 + 1e-6 and np.abs(offset[:2]).max() <= 0.008 + 1e-6
        assert pose[2, 2] > np.cos(np.radians(8.01))  # its -z, the view direction, within 8 degrees of down
    p = source.screen_centre + [0.002, -0.003, 0.15]
    q = source.solve_pose(source.q_view, p, LOOK_DOWN)
    source.world.set_qpos(q)
    pose = source.world.camera_pose(HAND_CAMERA)
    np.testing.assert_allclose(pose[:3, 3], p, atol=1e-7)
    np.testing.assert_allclose(pose[:3, :3], LOOK_DOWN, atol=1e-6)


@pytest.mark.parametrize("kind", ["black", "white", "grey", "noise"])
def test_no_board_means_found_false_and_no_values(kind):
    rng = np.random.default_rng(5)
    image = {
        "black": np.zeros((400, 640, 3), np.uint8),
        "white": np.full((400, 640, 3), 255, np.uint8),
        "grey": np.full((400, 640, 3), 128, np.uint8),
        "noise": rng.integers(0, 256, size=(400, 640, 3), dtype=np.uint8),
    }[kind]
    r = vision.read_board(image)
    assert not r.found and r.reason
    assert not r.values.any() and not r.confidence.any()
    assert not r.confident and r.uncertain.all()


def test_board_half_out_of_view_is_not_found(web2048):
    d, _, meta = web2048
    image = vision.load_bgr(str(d / "0013.png"))
    x, y, w, h = meta["0013.png"]["board_bbox_px"]
    cut = np.ascontiguousarray(image[:, : int(x + w / 2)])
    assert not vision.read_board(cut).found


def test_a_bar_over_a_tile_is_never_read_confidently_wrong(web2048, reader):
    d, labels, meta = web2048
    name = "0013.png"
    image = vision.load_bgr(str(d / name)).copy()
    x, y, w, h = meta[name]["board_bbox_px"]
    # A dark stylus-like bar from the top edge of the image down to the middle of cell (1, 2).
    cx, cy = x + w * 0.625, y + h * 0.375
    half = int(w * 0.04)
    image[: int(cy), int(cx) - half : int(cx) + half] = (40, 40, 45)
    r = reader.read(image)
    if r.found:
        truth = np.array(labels[name])
        assert not ((r.values != truth) & ~r.uncertain).any()
        assert r.uncertain[1, 2] or r.values[1, 2] == truth[1, 2]


def test_an_rgb_image_reads_as_its_bgr_copy(web2048, reader):
    d, labels, _ = web2048
    for name in ("0003.png", "0009.png", "0048.png"):
        bgr = vision.load_bgr(str(d / name))
        a = reader.read(bgr)
        b = reader.read(np.ascontiguousarray(bgr[..., ::-1]), channels="rgb")
        c = vision.read_board(np.ascontiguousarray(bgr[..., ::-1]), "rgb")
        assert a.found and b.found and c.found
        np.testing.assert_array_equal(a.values, b.values)
        np.testing.assert_array_equal(b.values, c.values)
        np.testing.assert_allclose(a.confidence, b.confidence, atol=1e-6)
        np.testing.assert_allclose(a.corners, b.corners, atol=1e-3)


def test_an_empty_read_of_a_cell_washed_out_by_glare_is_not_trusted(web2048, reader):
    d, labels, meta = web2048
    name = "0009.png"  # a 4096 at row 1, column 1
    image = vision.load_bgr(str(d / name)).copy()
    x, y, w, h = meta[name]["board_bbox_px"]
    cell = w * (1 - 5 * 0.03) / 4
    x0, y0 = int(x + w * 0.03 * 2 + cell), int(y + w * 0.03 * 2 + cell)
    image[y0 - 4:y0 + int(cell) + 4, x0 - 4:x0 + int(cell) + 4] = 255  # the tile clipped white
    r = reader.read(image)
    assert r.found
    assert labels[name][1][1] == 4096
    assert r.uncertain[1, 1] and r.confidence[1, 1] < r.threshold  # read, but not trusted: the robot re-captures
    assert not r.uncertain[0, 0]


def test_bad_images_are_value_errors():
    with pytest.raises(ValueError, match="'bgr' or 'rgb'"):
        vision.read_board(np.zeros((100, 100, 3), np.uint8), channels="bgra")
    with pytest.raises(ValueError, match="uint8"):
        vision.read_board(np.zeros((100, 100, 3), np.float32))
    with pytest.raises(ValueError, match="HxWx3"):
        vision.read_board(np.zeros((100, 100), np.uint8))
    with pytest.raises(ValueError, match="HxWx3"):
        vision.read_board(np.zeros((100, 100, 4), np.uint8))


def test_extractor_binding_errors_name_the_problem():
    ex = vision.BoardExtractor()
    with pytest.raises(ValueError, match="uint8"):
        ex.extract(np.zeros((50, 50, 3), np.int32))
    with pytest.raises(ValueError, match="4x2"):
        ex.extract_at(np.zeros((50, 50, 3), np.uint8), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="convex"):
        ex.extract_at(np.zeros((50, 50, 3), np.uint8), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="contiguous"):
        ex.extract(np.zeros((50, 100, 3), np.uint8)[:, ::2])


def test_image_utilities_round_trip():
    rng = np.random.default_rng(1)
    image = rng.integers(0, 256, size=(60, 80, 3), dtype=np.uint8)
    src = np.array([[0, 0], [80, 0], [80, 60], [0, 60]], np.float64)
    ident = vision.perspective_transform(src, src)
    np.testing.assert_allclose(ident, np.eye(3), atol=1e-9)
    np.testing.assert_array_equal(vision.warp_perspective(image, ident, 80, 60), image)
    shift = vision.perspective_transform(src, src + [5, 3])
    moved = vision.warp_perspective(image, shift, 80, 60, [7, 7, 7])
    np.testing.assert_array_equal(moved[3:, 5:], image[:-3, :-5])
    assert (moved[:3] == 7).all()
    assert vision.resize(image, 40, 30).shape == (30, 40, 3)
    assert vision.gaussian_blur(image, 1.5).std() < image.std()
    with pytest.raises(ValueError, match="degenerate"):
        vision.perspective_transform(src, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="3x3"):
        vision.warp_perspective(image, np.eye(2), 10, 10)
    with pytest.raises(RuntimeError, match="cannot read"):
        vision.load_bgr("/nonexistent/image.png")


def test_random_images_never_crash_and_never_give_a_board_silently(reader):
    rng = np.random.default_rng(2048)
    for i in range(40):
        h, w = rng.integers(1, 500, size=2)
        image = rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8)
        if i % 2:  # blocky images: big flat rectangles, some in the board's colour
            image = np.repeat(np.repeat(image[: h // 40 + 1, : w // 40 + 1], 40, 0), 40, 1)[:h, :w]
            image[rng.random(image.shape[:2]) < 0.3] = (160, 173, 187)
        r = reader.read(np.ascontiguousarray(image))
        assert r.values.shape == (4, 4) and r.confidence.shape == (4, 4)
        if not r.found:
            assert r.reason and not r.values.any()
        else:
            assert set(np.unique(r.values)) <= set(vision.CLASSES)


def test_a_found_reading_has_the_documented_types(web2048, reader):
    d, labels, _ = web2048
    r = reader.read(vision.load_bgr(str(d / "0000.png")))
    assert r.found and r.reason == ""
    assert r.values.dtype == np.int64 and r.confidence.dtype == np.float32 and r.corners.shape == (4, 2)
    assert ((0 <= r.confidence) & (r.confidence <= 1)).all()
    assert r.threshold == vision.CONFIDENCE_THRESHOLD


def test_importing_the_reader_loads_neither_the_trainer_nor_the_image_sources():
    code = "import sys, baxter2048.vision; print(sorted(m for m in sys.modules if m.startswith('baxter2048.vision.')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['baxter2048.vision.reader', 'baxter2048.vision.tile_model']"


def test_the_viewing_pose_figures_are_fractions_beside_an_ideal_baseline(reader):
    from baxter2048.vision.viewing_pose import measure

    try:
        res = measure(reader, "nominal", count=3, seed=5)
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo hand camera here: {exc}")
    for r in (res, res["ideal_baseline"]):
        assert r["boards"] == 3
        assert 0 <= r["tiles_right"] <= 1 and 0 <= r["boards_confident"] <= r["boards_found"] <= 1
    assert res["ideal_baseline"]["boards_found"] == 1.0 and res["ideal_baseline"]["tiles_right"] == 1.0
    assert res["level"] == "nominal" and sum(res["largest_tiles"].values()) == 3
    with pytest.raises(ValueError, match="levels"):
        measure(reader, "extreme", count=1)


def test_images_that_are_no_upright_board_are_never_read_confidently_wrong(reader):
    from baxter2048.vision.fuzz import run_fuzz

    try:
        out = run_fuzz(random_images=300, transformed_images=90, seed=3, reader=reader)
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo hand camera here: {exc}")
    assert out["crashes"] == 0, out["examples"]
    assert out["confident_errors"] == 0, out["examples"]
    assert out["transformed"]["found"] >= 80  # the boards are found: it is the reading that must doubt


def test_a_transposed_hand_camera_image_of_an_opening_is_not_read_confidently(reader):
    from baxter2048.vision.fuzz import transform

    try:
        source = HandCameraSource()
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"no MuJoCo hand camera here: {exc}")
    rng = np.random.default_rng(5)
    for _ in range(6):
        board = np.where(rng.random((4, 4)) < 0.3, 2, 0)
        view = source.view(board, rng)
        for op in (1, 2, 3, 4, 5, 7):  # every symmetry that changes a 2
            r = reader.read(transform(view.image_bgr, op))
            assert not r.confident or np.array_equal(r.values, transform(board, op)), op
