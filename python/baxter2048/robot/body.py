"""The robot's body: everything the loop does to the world. It moves the arm to the viewing pose (or
a re-capture pose a few mm and a degree off it), takes the hand camera's picture, and swipes through
the iLQR controller, keeping one plan per direction.

It returns what its joints and camera give (images, the arm's touches as the simulator logs them, swipe
results); it neither reads the game nor decides anything.
"""

from __future__ import annotations

import time

import numpy as np

from baxter2048 import control, kinematics, sim
from baxter2048.robot.settings import RobotSettings

KNOT_S = 0.012  # one joint target per servo knot


def min_jerk(q0: np.ndarray, q1: np.ndarray, duration: float, knot: float = KNOT_S) -> np.ndarray:
    """Joint targets from q0 to q1 along a minimum-jerk profile, one a knot."""
    n = max(1, int(round(duration / knot)))
    s = (np.arange(1, n + 1) / n)[:, None]
    return q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: the rotation by `angle` about the unit vector `axis`."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class Body:
    """The arm, its hand camera and its swipes in one world.

    rng draws the re-capture poses. plans: swipe plans by action; every game starts from the same
    viewing pose in the same scene, so callers may share one dict across bodies (the plans are data;
    any world of the scene runs them). timings: a dict of seconds by stage ("move_to_view", "render",
    "solve", "swipe") that the body adds to; video: a VideoRecorder or None.
    """

    def __init__(self, world, settings: RobotSettings | None = None, rng: np.random.Generator | None = None,
                 plans: dict | None = None, timings: dict | None = None, video=None):
        self.world = world
        self.settings = settings or RobotSettings()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.timings = timings if timings is not None else {}
        self.video = video
        self.camera_arm = kinematics.Arm(tip="right_hand_camera")
        self.view_q = np.asarray(sim.VIEWING_Q, dtype=np.float64)
        self.view_pose = self.camera_arm.fk(self.view_q)
        world.set_qpos(self.view_q)
        world.step(1, ctrl=self.view_q)
        self.controller = control.SwipeController(world, threads=self.settings.planner_threads,
                                                  max_iterations=self.settings.max_iterations)
        self.plans: dict[int, object] = plans if plans is not None else {}

    def _time(self, stage: str, seconds: float) -> None:
        self.timings[stage] = self.timings.get(stage, 0.0) + seconds

    # ------------------------------------------------------------------ arm and camera
    def recapture_q(self) -> np.ndarray:
        """A viewing pose a few mm and a degree off the nominal one, solved by IK."""
        s = self.settings
        shift = self.rng.normal(size=3)
        shift *= s.recapture_shift_m / np.linalg.norm(shift)
        axis = self.rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        pose = self.view_pose.copy()
        pose[:3, :3] = pose[:3, :3] @ _rotation(axis, s.recapture_tilt_rad)
        pose[:3, 3] += shift
        return self.camera_arm.ik(pose, self.view_q)

    def move_to(self, q_target: np.ndarray) -> list:
        """A smooth joint trajectory from the servo targets to q_target, then a hold to settle.
        Returns the touches the move made (sim.Touch)."""
        t0 = time.perf_counter()
        s = self.settings
        traj = min_jerk(np.asarray(self.world.ctrl, dtype=np.float64)[:7], q_target, s.move_time_s)
        hold = np.repeat(q_target[None], max(1, int(round(s.settle_s / KNOT_S))), axis=0)
        touches = self.world.follow(np.vstack([traj, hold]))
        self._time("move_to_view", time.perf_counter() - t0)
        return touches

    def capture(self) -> np.ndarray:
        """The hand camera's picture, H x W x 3 uint8 RGB."""
        t0 = time.perf_counter()
        rgb = self.world.hand_image()
        self._time("render", time.perf_counter() - t0)
        if self.video is not None:
            self.video.add(self.world, rgb)
        return rgb

    # ------------------------------------------------------------------ swipes
    def plan(self, action: int, fresh: bool = False):
        """(plan, seconds) for a swipe: made once per direction, re-solved warm when `fresh` (or with
        replan_every_move) from the arm's actual state."""
        t0 = time.perf_counter()
        cached = self.plans.get(action)
        if cached is None:
            plan = self.controller.plan(action)
        elif fresh or self.settings.replan_every_move:
            plan = self.controller.replan(cached, 0)
        else:
            plan = cached
        self.plans[action] = plan
        solve = time.perf_counter() - t0
        self._time("solve", solve)
        return plan, solve

    def swipe(self, action: int, fresh: bool = False):
        """(control.SwipeResult, solve seconds): the swipe for `action` executed with its feedback gains."""
        plan, solve = self.plan(action, fresh)
        if self.video is not None:
            self.video.before_swipe(self.world)
        t0 = time.perf_counter()
        result = self.controller.execute(plan)
        self._time("swipe", time.perf_counter() - t0)
        if self.video is not None:
            self.video.add_swipe(self.world, result)
        return result, solve
