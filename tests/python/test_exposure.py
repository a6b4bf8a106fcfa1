"""The robot's exposure control: spot metering on the board's gaps (robot/exposure.py)."""

import numpy as np
import pytest
from baxter2048 import display, sim, vision
from baxter2048.reality import Reality
from baxter2048.robot.exposure import GAP_LUMA_NOMINAL, ExposureControl, gap_points
from baxter2048.vision.reality_camera import camera_over_phone
from baxter2048.vision.viewing_pose import ViewingPose, play_board

TWO_TILES = np.array([[0, 2, 0, 0], [0, 0, 0, 0], [0, 0, 0, 2], [0, 0, 0, 0]])


@pytest.fixture(scope="module")
def reader():
    return vision.BoardReader()


def _at_viewing_pose(reality, board):
    pose = ViewingPose()
    world = sim.World(reality=reality)
    q, reached = camera_over_phone(pose.camera, world, *pose.target)
    assert reached
    world.set_qpos(q)
    world.set_screen(display.draw(board, score=0))
    return world


def test_gap_points_lie_on_the_gaps_and_not_in_the_cells():
    pts = gap_points(display.LAYOUT)
    lay = display.LAYOUT
    assert len(pts) == 10 * 24
    x0, y0 = lay.board_left, lay.board_top
    for u, v in pts:
        x, y = x0 + u * lay.board_size, y0 + v * lay.board_size
        inside = [lay.cell_px(r, c) for r in range(4) for c in range(4)]
        s = lay.pixel_ratio
        assert not any(a / s <= x <= b / s and c / s <= y <= d / s for a, c, b, d in inside)


def test_the_nominal_world_meters_at_the_target_whatever_the_board(reader):
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    control = ExposureControl(world)
    for i in range(3):
        world.set_screen(display.draw(play_board(np.random.default_rng([7, i])), score=0))
        image = world.hand_image()
        r = reader.read(image, "rgb")
        assert r.found
        assert control.meter(image, r.corners) == pytest.approx(GAP_LUMA_NOMINAL, abs=0.005)
        assert not control.update(image, r)  # nothing to correct
    assert world.exposure_ev == 0.0


def test_a_board_clipped_white_is_read_after_the_robot_darkens_the_exposure(reader):
    # A hard world whose auto-exposure (metering the darker table) leaves the phone's page clipped: every
    # empty cell of a two-tile board is read below the threshold until the robot sets the exposure.
    world = _at_viewing_pose(Reality.sample("hard", 4000000), TWO_TILES)
    control = ExposureControl(world)
    image = world.hand_image()
    first = reader.read(image, "rgb")
    assert first.found and first.uncertain.sum() >= 10
    assert control.update(image, first)
    assert -1.0 < world.exposure_ev < -0.4
    second = reader.read(world.hand_image(), "rgb")
    assert second.confident and (second.values == TWO_TILES).all()


def test_the_exposure_compensation_is_checked():
    world = sim.World()
    for bad in (float("nan"), float("inf"), sim.EXPOSURE_EV_LIMIT + 0.5):
        with pytest.raises(ValueError, match="exposure compensation"):
            world.set_exposure_ev(bad)
    world.set_exposure_ev(-1.25)
    assert world.exposure_ev == -1.25
    with world.robot_side():  # a setting of the camera, not the world's truth
        world.set_exposure_ev(0.5)
        assert world.exposure_ev == 0.5
