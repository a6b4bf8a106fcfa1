"""The reader alone at the robot's viewing pose, under a level of the reality distribution: boards of
random play shown on the phone (the phone's own look), each in its own drawn world (sim.World(reality=
...): the phone placed, the camera at its true mount, the light, the true camera's optics), seen by
the hand camera from the viewing pose over where the phone lies, read by a BoardReader without the
game's rules. The figures of `baxter2048 bench vision --reality LEVEL`.

The viewing pose is placed over the phone's true pose (the robot's localization finds it to about a
millimetre): this measures the reader, not the localization.
"""

from __future__ import annotations

import numpy as np

from baxter2048 import display, game, sim
from baxter2048.reality import Reality
from baxter2048.vision.hand_camera import HAND_CAMERA, HandCameraSource
from baxter2048.vision.reality_camera import camera_over_phone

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
    """The world under a drawn reality with the arm at the viewing pose over where the phone lies: the
    nominal viewing pose (sim.VIEWING_Q: the camera 17 cm above the screen's centre, looking straight
    down) carried to the phone's true placement and solved on the robot's own model, as the robot
    would once it has found the phone."""

    def __init__(self):
        self.camera = HandCameraSource()  # the robot's own model (no reality): its IK
        self.camera.world.set_qpos(sim.VIEWING_Q)
        t = self.camera.world.camera_pose(HAND_CAMERA)
        self.target = (t[:3, 3].copy(), t[:3, :3].copy())
        self.ideal = sim.World()
        self.ideal.set_qpos(sim.VIEWING_Q)

    def see(self, board: np.ndarray, score: int, reality: Reality) -> tuple[np.ndarray, bool]:
        """(the hand camera's RGB image of the phone showing `board` in the world of `reality`, whether
        the viewing pose was reached)."""
        world = sim.World(reality=reality)
        q, converged = camera_over_phone(self.camera, world, *self.target)
        world.set_qpos(q)
        world.set_screen(display.draw(board, score=score))
        return world.hand_image(), converged

    def see_ideal(self, board: np.ndarray, score: int) -> np.ndarray:
        """The same board in the ideal world (what the robot believes), at sim.VIEWING_Q."""
        self.ideal.set_screen(display.draw(board, score=score))
        return self.ideal.hand_image()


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
    world Reality.sample(level, seed * 100_003 + i)); the same boards in the ideal world as the
    baseline, and with `baseline_reader` on the same images if given. `unreached`: boards whose
    viewing pose the arm's IK did not reach to its tolerance (their images count all the same)."""
    realities = [Reality.sample(level, seed * 100_003 + i) for i in range(count)]  # a bad level fails first
    pose = ViewingPose()
    boards, seen, ideal, base, unreached = [], [], [], [], 0
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        board = play_board(rng)
        score = int(rng.integers(0, 100_000))
        image, reached = pose.see(board, score, realities[i])
        unreached += not reached
        boards.append(board)
        seen.append(reader.read(image, "rgb"))
        ideal.append(reader.read(pose.see_ideal(board, score), "rgb"))
        if baseline_reader is not None:
            base.append(baseline_reader.read(image, "rgb"))
    out = {"level": level, "seed": seed, **score_readings(seen, boards), "unreached": unreached,
           "ideal_baseline": score_readings(ideal, boards)}
    if baseline_reader is not None:
        out["baseline_weights"] = score_readings(base, boards)
    largest = [int(b.max()) for b in boards]
    out["largest_tiles"] = {str(v): largest.count(v) for v in sorted(set(largest))}
    return out
