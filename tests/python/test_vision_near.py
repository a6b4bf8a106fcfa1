"""BoardExtractor.extract_near / BoardReader.read(expected=...): where the board is expected, its outline
is refined and verified there; a board that is not there (moved, gone) is searched for as extract does."""

import numpy as np
import pytest
import torch
from baxter2048 import vision
from baxter2048.vision.screen_camera import web2048_views

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def reader():
    return vision.BoardReader()


@pytest.fixture(scope="module")
def views():
    return list(web2048_views(warped=True, seed=5))[:20]


def test_the_board_where_it_is_expected_is_found_there_as_well_as_the_full_search_finds_it(reader, views):
    full_err, near_err = [], []
    for v in views:
        full = reader.extractor.extract(v.image_bgr)
        assert full.found, full.reason
        near = reader.extractor.extract_near(v.image_bgr, full.corners + 0.4)
        assert near.found and near.near and not full.near
        # Refined from the same edges: as close to the true corners (the robust line fits start from
        # other points, so a corner may differ by a few tenths of a pixel in a blurred, noisy view).
        full_err.append(np.abs(full.corners - v.corners).max())
        near_err.append(np.abs(near.corners - v.corners).max())
        a, b = reader.read(v.image_bgr), reader.read(v.image_bgr, expected=full.corners + 0.4)
        both = ~a.uncertain & ~b.uncertain
        np.testing.assert_array_equal(a.values[both], b.values[both])
        np.testing.assert_array_equal(b.values[~b.uncertain], v.board[~b.uncertain])
    assert np.median(near_err) <= np.median(full_err) + 0.02 and max(near_err) <= max(full_err) + 0.1


def test_a_board_that_moved_from_where_it_was_expected_is_found_by_the_full_search(reader, views):
    for v in views[:8]:
        full = reader.extractor.extract(v.image_bgr)
        for shift in ((6.0, 0.0), (0.0, -9.0), (25.0, 30.0)):
            near = reader.extractor.extract_near(v.image_bgr, full.corners + np.array(shift, np.float32))
            assert near.found and not near.near, shift  # where it really is, by the search of the image
            np.testing.assert_allclose(near.corners, full.corners, atol=1e-4)


def test_no_board_where_one_is_expected_is_not_found_with_the_full_searchs_reason(reader, views):
    blank = np.full_like(views[0].image_bgr, 200)
    corners = reader.extractor.extract(views[0].image_bgr).corners
    near, full = reader.extractor.extract_near(blank, corners), reader.extractor.extract(blank)
    assert not near.found and not near.near and near.reason == full.reason
    r = reader.read(blank, expected=corners)
    assert not r.found and r.reason == full.reason


def test_expected_corners_that_are_no_outline_are_searched_for_or_refused(reader, views):
    image = views[0].image_bgr
    full = reader.extractor.extract(image)
    crossed = full.corners[[0, 2, 1, 3]]  # not convex: no outline to start from
    near = reader.extractor.extract_near(image, crossed)
    assert near.found and not near.near
    with pytest.raises(ValueError, match="finite"):
        reader.extractor.extract_near(image, np.full((4, 2), np.nan))
    with pytest.raises(ValueError, match="extract_near"):
        reader.extractor.extract_near(image, np.zeros((3, 2)))
