"""`bench robot` reports the robot's time per move as simulated robot seconds (robot_s_per_move, the
same as sim_s_per_move), beside its moves per wall-second and the floor measured in the same run."""

import pytest
from baxter2048 import bench


@pytest.fixture(scope="module")
def figures():
    return bench.load("robot").run_benchmark(quick=True, moves=4)


def test_robot_s_per_move_is_the_simulated_robot_time_per_move(figures):
    assert figures["robot_s_per_move"] == figures["sim_s_per_move"]
    assert 0.5 < figures["robot_s_per_move"] <= 1.0 + 0.6 / figures["moves"], "a second a move, plus the first look"
    assert figures["moves"] == 4


def test_throughput_is_against_the_floor_of_the_same_run(figures):
    assert figures["robot_moves_per_s"] > 0 and figures["floor_moves_per_s"] > 0
    assert figures["ratio_to_floor"] == pytest.approx(figures["robot_moves_per_s"] / figures["floor_moves_per_s"])
    assert figures["wall_s_per_move"] == pytest.approx(1.0 / figures["robot_moves_per_s"])
    text = bench.load("robot").format_result(figures)
    assert "robot s per move (simulated)" in text and "robot/floor" in text


class _CountingWorld:
    """Records what the floor does to its world, in order."""

    def __init__(self):
        self.calls = []

    def set_qpos(self, q):
        self.calls.append("set_qpos")

    def step(self, n, ctrl=None):
        self.calls.append(("step", n))

    def hand_image(self):
        self.calls.append("render")


def test_the_floor_renders_once_before_its_clock_then_steps_and_renders_once_a_move(monkeypatch):
    made = []

    def make():
        made.append(_CountingWorld())
        return made[-1]

    started = []
    real = bench.load("robot").time.perf_counter
    monkeypatch.setattr(bench.load("robot").time, "perf_counter",
                        lambda: started.append(list(made[-1].calls)) or real())
    bench.load("robot").floor_seconds(3, 17, make_world=make)
    assert started[0] == ["set_qpos", "render"], "the GL context is made before the clock starts"
    assert made[0].calls[2:] == [("step", 17), "render"] * 3
