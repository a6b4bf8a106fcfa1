"""The reader alone at the robot's viewing pose, under a level of the reality distribution: boards of
random play shown on the phone (the phone's own look), rendered by the hand camera at sim.VIEWING_Q,
each seen through its own drawn camera and light (camera_optics.CameraModel), read by a BoardReader
without the game's rules. The figures of `baxter2048 bench vision --reality LEVEL`.

The phone lies at its nominal spot: the world does not place it by the reality yet, so only the
drawn camera and light differ from the robot's beliefs.
"""

from __future__ import annotations

import numpy as np

from baxter2048 import display, game, sim
from baxter2048.camera_optics import CameraModel
from baxter2048.reality import Reality

LARGEST = 4096
# A descending chain laid along a snake from one corner: where the large tiles of a played game lie.
_SNAKE = (0, 1, 2, 3, 7, 6, 5, 4, 8, 9, 10, 11, 15, 14, 13, 12)


def play_board(rng: np.random.Generator) -> np.ndarray:
    """A board of random play with tiles up to LARGEST: a largest tile drawn log-uniformly from 2 to
    LARGEST, a descending chain below it (each smaller power kept with probability 3/4, down to 8) on
    a snake from a random corner, then 0-120 uniformly random legal moves with the game's spawns
    (stopping before a move that would make a tile above LARGEST or when the game is over)."""
    top = 2 ** int(rng.integers(1, LARGEST.bit_length()))
    start = np.zeros(16, np.int64)
    value, pos = top, 0
    while value >= 8 and pos < 8:
        if value == top or rng.random() < 0.75:
            start[_SNAKE[pos]] = value
            pos += 1
        value //= 2
    empty = np.flatnonzero(start == 0)
    for cell in rng.choice(empty, size=2, replace=False):  # the two tiles a game starts with
        start[cell] = 2 if rng.random() < 0.9 else 4
    board = np.rot90(start.reshape(4, 4), int(rng.integers(4)))
    if rng.random() < 0.5:
        board = board[:, ::-1]
    g = game.Game.from_board(np.ascontiguousarray(board), seed=int(rng.integers(0, 2**31 - 1)))
    for _ in range(int(rng.integers(0, 121))):
        legal = g.legal_actions()
        if not legal:
            break
        after = g.copy()
        after.step(int(legal[rng.integers(len(legal))]))
        if after.max_tile > LARGEST:
            break
        g = after
    return g.board


class ViewingPose:
    """The world with the arm at the viewing pose and the phone at its nominal spot."""

    def __init__(self):
        self.world = sim.World()
        self.world.set_qpos(sim.VIEWING_Q)
        self.k = self.world.camera_intrinsics()
        self.camera_pose = self.world.camera_pose()
        self.screen = self.world.screen_frame

    def render(self, board: np.ndarray, score: int) -> np.ndarray:
        """The pinhole render (RGB) of the phone showing `board`."""
        self.world.set_screen(display.draw(board, score=score))
        return self.world.hand_image()

    def see(self, render_rgb: np.ndarray, reality: Reality) -> np.ndarray:
        """The render through the reality's camera and light (RGB)."""
        cam = CameraModel(reality, self.k)
        return cam.see(render_rgb, camera_pose=self.camera_pose, screen=self.screen)


def score_readings(readings, boards) -> dict:
    """tiles_right (over every tile shown, a board not found counting all its tiles wrong),
    boards_confident (found and every cell at or above the threshold) and boards_found, as fractions;
    confident_errors: tiles read wrong with confidence at or above the threshold."""
    right = confident = found = confident_errors = 0
    for r, b in zip(readings, boards):
        if not r.found:
            continue
        found += 1
        ok = r.values == b
        right += int(ok.sum())
        confident += bool(r.confident)
        confident_errors += int((~ok & ~r.uncertain).sum())
    n = len(boards)
    return {"boards": n, "tiles_right": right / (16 * n), "boards_confident": confident / n,
            "boards_found": found / n, "confident_errors": confident_errors}


def measure(reader, level: str, count: int = 200, seed: int = 0, baseline_reader=None) -> dict:
    """The viewing-pose figures at `level` over `count` boards (board i from generator (seed, i), its
    reality Reality.sample(level, seed * 100_003 + i)); the same boards at `ideal` (the render as the
    robot believes it) as the baseline, and with `baseline_reader` under the same draws if given."""
    pose = ViewingPose()
    boards, seen, ideal, base = [], [], [], []
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        board = play_board(rng)
        render = pose.render(board, int(rng.integers(0, 100_000)))
        image = pose.see(render, Reality.sample(level, seed * 100_003 + i))
        boards.append(board)
        seen.append(reader.read(image, "rgb"))
        ideal.append(reader.read(render, "rgb"))
        if baseline_reader is not None:
            base.append(baseline_reader.read(image, "rgb"))
    out = {"level": level, "seed": seed, **score_readings(seen, boards),
           "ideal_baseline": score_readings(ideal, boards)}
    if baseline_reader is not None:
        out["baseline_weights"] = score_readings(base, boards)
    largest = [int(b.max()) for b in boards]
    out["largest_tiles"] = {str(v): largest.count(v) for v in sorted(set(largest))}
    return out
