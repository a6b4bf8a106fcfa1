"""The tile MLP (vision.tile_model), its checkpoints, the training data pipeline (views, screen_camera,
harvest) and a tiny end-to-end `train-digits` run (vision.train)."""

import argparse

import numpy as np
import pytest
import torch
from baxter2048 import vision
from baxter2048.vision import harvest, tile_model, train
from baxter2048.vision.screen_camera import ScreenCameraSource
from baxter2048.vision.views import random_board, render_views

torch.set_num_threads(1)


def test_network_shape_is_1026_500_17():
    m = tile_model.TileMLP()
    assert m.hidden.in_features == 1026 == tile_model.INPUTS and m.hidden.out_features == 500
    assert m.out.out_features == len(tile_model.CLASSES) == 17
    assert tile_model.CLASSES[0] == 0 and tile_model.CLASSES[-1] == 65536
    assert m(torch.zeros(3, 1026)).shape == (3, 17)


def test_features_are_the_tile_and_how_much_of_its_cell_is_near_the_clip_level():
    tiles = np.linspace(-1, 1, 2 * 1024, dtype=np.float32).reshape(2, 1024)
    cells = np.full((2, 32, 32), 100, np.uint8)
    cells[0, :16] = 240  # half the cell near the clip level, none at it
    cells[1] = 255
    x = tile_model.features(tiles, cells)
    assert x.shape == (2, 1026) and x.dtype == np.float32
    np.testing.assert_array_equal(x[:, :1024], tiles)
    np.testing.assert_allclose(x[:, 1024:], [[0.5, 0.0], [1.0, 1.0]])
    np.testing.assert_array_equal(tile_model.features(tiles, cells, inputs=1024), tiles)  # format 1


def test_tile_only_checkpoints_still_load(tmp_path):
    p = tmp_path / "old.pt"
    tile_model.save_checkpoint(tile_model.TileMLP(inputs=1024), p, {})
    model, _ = tile_model.load_model(p)
    assert model.inputs == 1024
    reader = vision.BoardReader(p)
    values, conf = reader.classify_tiles(np.zeros((16, 1024), np.float32), np.zeros((16, 32, 32), np.uint8))
    assert values.shape == conf.shape == (16,)


def test_class_indices_invert_the_class_values():
    board = tile_model.CLASS_VALUES[[0, 1, 16, 5] * 4].reshape(4, 4)
    np.testing.assert_array_equal(tile_model.class_indices(board), [0, 1, 16, 5] * 4)
    assert tile_model.class_indices(board).dtype == np.int64
    with pytest.raises(KeyError):
        tile_model.class_indices(np.full((4, 4), 3))


def test_checkpoint_round_trip(tmp_path):
    torch.manual_seed(0)
    m = tile_model.TileMLP()
    p = tmp_path / "w.pt"
    tile_model.save_checkpoint(m, p, {"note": "test"})
    loaded, meta = tile_model.load_model(p)
    x = torch.rand(200, 1026) * 2 - 1
    # Stored as float16: outputs agree to float16 precision, decisions exactly.
    torch.testing.assert_close(loaded(x), m(x), atol=2e-3, rtol=2e-3)
    assert torch.equal(loaded(x).argmax(1), m(x).argmax(1))
    assert meta == {"note": "test"}
    assert p.stat().st_size < 1.2e6


def test_corrupt_or_missing_checkpoints_are_clear_errors(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint at all")
    with pytest.raises(ValueError, match="bad.pt.*corrupt"):
        tile_model.load_model(bad)
    good = tmp_path / "good.pt"
    tile_model.save_checkpoint(tile_model.TileMLP(), good, {})
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(good.read_bytes()[:5000])
    with pytest.raises(ValueError, match="truncated.pt"):
        tile_model.load_model(truncated)
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    with pytest.raises(ValueError, match="not a baxter2048 digits checkpoint"):
        tile_model.load_model(foreign)
    with pytest.raises(FileNotFoundError, match="missing.pt"):
        tile_model.load_model(tmp_path / "missing.pt")


def test_shipped_weights_load():
    model, meta = tile_model.load_model()
    # Held-out hand-camera images: 26 of the 3,904 tiles wrong, 24 of them on two boards the extractor
    # found a column off (MODELS.md); the reader doubts nearly all of those.
    assert meta["test"]["tile_accuracy"] >= 0.993 and meta["test"]["confident_error_rate"] <= 0.001
    assert model.hidden.out_features == 500


def test_random_boards_cover_every_class_a_quarter_empty_and_follow_the_seed():
    rng = np.random.default_rng(3)
    boards = np.stack([random_board(rng) for _ in range(100)])
    counts = np.array([(boards == v).sum() for v in tile_model.CLASSES])
    assert counts[1:].min() > 0.8 * counts[1:].mean()  # the 16 values alike
    assert abs(counts[0] / boards.size - 0.25) < 0.04  # a quarter of the cells empty
    again = np.stack([random_board(np.random.default_rng(3)) for _ in range(1)])
    np.testing.assert_array_equal(again[0], boards[0])


def test_jittered_corners_stay_close_and_follow_the_seed():
    c = np.array([[100, 100], [300, 100], [300, 300], [100, 300]], np.float32)
    a = harvest.jitter_corners(c, np.random.default_rng(1))
    b = harvest.jitter_corners(c, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    assert 0 < np.abs(a - c).max() < 0.1 * 200


@pytest.fixture(scope="module")
def screen_source():
    return ScreenCameraSource()


def test_screen_views_are_found_where_the_truth_says(screen_source):
    ex = vision.BoardExtractor()
    for i in range(4):
        rng = np.random.default_rng([99, i])
        view = screen_source.view(random_board(rng), rng)
        e = ex.extract(view.image_bgr)
        assert e.found, e.reason
        assert np.abs(e.corners - view.corners).max() < 2.0


def test_harvest_counts_tiles_and_marks_outliers(screen_source):
    ex = vision.BoardExtractor()
    views = list(render_views(screen_source, seed=5, count=3))
    tiles, stats = harvest.harvest_tiles(views, ex, np.random.default_rng(0), augment=2, outliers_per_image=2)
    assert stats["images"] == 3 and stats["not_found"] == 0
    assert tiles.tiles.shape[1] == tile_model.INPUTS and tiles.tiles.dtype == np.float32
    assert len(tiles.tiles) == len(tiles.labels) == len(tiles.image_ids)
    known = tiles.labels >= 0
    assert known.sum() >= 3 * 16 * 3  # detection + 2 jittered copies of each board, at least
    outliers = stats["outlier_tiles"] + stats["washed_out"] + stats["transformed"]
    assert (tiles.labels == harvest.OUTLIER).sum() == outliers and stats["outlier_tiles"] > 0
    assert np.abs(tiles.tiles).max() <= 1.0


class _FixedOp:
    """The rng's draw of the symmetry, pinned; the cells in order."""

    def __init__(self, op):
        self.op = op

    def integers(self, low, high):
        return self.op

    def permutation(self, n):
        return np.arange(n)


def test_a_numbered_cell_seen_transformed_is_an_outlier_unless_its_glyph_is_symmetric(screen_source):
    ex = vision.BoardExtractor()
    board = np.array([[2, 8, 2, 8], [8, 2, 8, 2], [2048, 8, 0, 8], [8, 2, 8, 2]])
    view = screen_source.view(board, np.random.default_rng([5, 1]))
    e = ex.extract(np.ascontiguousarray(view.image_bgr))
    assert e.found
    y = tile_model.class_indices(board)
    values = board.reshape(-1)[board.reshape(-1) > 0]
    for op, kept in ((4, ()), (1, ()), (6, (8,)), (7, ())):  # transpose, a quarter turn, the mirrors
        x, labels = harvest.transformed_outliers(e.tiles, e.cells, y, _FixedOp(op), 16)
        assert len(labels) == len(values) == len(x)  # every numbered cell, the empty one left out
        for value, label in zip(values, labels):
            assert label == (tile_model.CLASS_INDEX[value] if value in kept else harvest.OUTLIER), (op, value)


def test_tiny_training_run_writes_weights_and_report(tmp_path):
    out = tmp_path / "w.pt"
    parser = argparse.ArgumentParser()
    train.add_arguments(parser)
    args = parser.parse_args(
        [
            "--tiles",
            "64",
            "--epochs",
            "2",
            "--test-images",
            "2",
            "--source",
            "screen",
            "--out",
            str(out),
            "--report-dir",
            str(tmp_path / "report"),
            "--json",
            str(tmp_path / "f.json"),
            "--no-progress",
        ]
    )
    assert train.run(args) == 0
    model, meta = tile_model.load_model(out)
    assert meta["seed"] == 0 and meta["test"]["images"] == 2
    assert (tmp_path / "report" / "confusion_test.png").stat().st_size > 1000
    assert "| 2048 |" in (tmp_path / "report" / "accuracy_test.md").read_text()


def test_cli_rejects_too_few_tiles(capsys):
    parser = argparse.ArgumentParser()
    train.add_arguments(parser)
    assert train.run(parser.parse_args(["--tiles", "3"])) == 2


def test_boards_of_random_play_reach_4096_and_never_beyond():
    from baxter2048.vision.viewing_pose import play_board

    boards = [play_board(np.random.default_rng([3, i])) for i in range(60)]
    largest = [int(b.max()) for b in boards]
    assert max(largest) == 4096 and min(largest) <= 64
    assert all(set(np.unique(b)) <= set(vision.CLASSES) for b in boards)
    np.testing.assert_array_equal(play_board(np.random.default_rng([3, 7])), boards[7])


def test_flat_images_through_a_drawn_camera_keep_their_board_where_the_truth_says():
    from baxter2048.reality import Reality
    from baxter2048.vision.reality_camera import RealityScreenSource, optics_on_flat

    ex = vision.BoardExtractor()
    source = RealityScreenSource()
    for i in range(4):
        rng = np.random.default_rng([98, i])
        view = source.view(random_board(rng), rng)
        e = ex.extract(view.image_bgr)
        assert e.found, e.reason
        assert np.abs(e.corners - view.corners).max() < 2.5
    # At ideal the camera changes nothing.
    image = np.random.default_rng(1).integers(0, 256, (60, 80, 3), dtype=np.uint8)
    corners = np.array([[10, 10], [60, 10], [60, 50], [10, 50]], np.float32)
    out, c = optics_on_flat(image, corners, Reality.sample("ideal", 0), np.random.default_rng(2))
    np.testing.assert_array_equal(out, image)
    np.testing.assert_allclose(c, corners, atol=1e-4)


def test_a_cell_washed_out_in_a_view_is_harvested_as_an_outlier_with_its_cell_at_the_clip_level(screen_source):
    ex = vision.BoardExtractor()
    rng = np.random.default_rng([97, 0])
    view = screen_source.view(np.full((4, 4), 64), rng)
    e = ex.extract(view.image_bgr)
    washed = view.image_bgr.copy()
    c = harvest.cell_centres(e.corners, ex.padding)[5]  # cell (1, 1) clipped white
    side = np.linalg.norm(e.corners[1] - e.corners[0]) * 0.13
    washed[int(c[1] - side):int(c[1] + side), int(c[0] - side):int(c[0] + side)] = 255
    view.image_bgr = washed
    tiles, stats = harvest.harvest_tiles([view], ex, np.random.default_rng(0), augment=2, outliers_per_image=0,
                                         transformed_per_image=0)
    labels = tiles.labels.reshape(3, 16)  # the detection and both jittered cuts
    assert (labels[:, 5] == harvest.OUTLIER).all() and stats["washed_out"] == 3  # it shows nothing
    assert (np.delete(labels, 5, axis=1) == tile_model.CLASS_INDEX[64]).all()
    near_clip = tiles.tiles[:, 1024].reshape(3, 16)
    assert (near_clip[:, 5] > 0.9).all() and (np.delete(near_clip, 5, axis=1) < 0.1).all()
