"""A re-capture pose the arm cannot reach is drawn again, then the viewing pose itself: a phone near
the edge of the reach must not end a game with an IK error."""

import numpy as np
from baxter2048 import kinematics
from baxter2048.robot import body as body_mod
from baxter2048.robot.settings import RobotSettings


class _Arm:
    def __init__(self, reachable_after: int):
        self.calls = 0
        self.reachable_after = reachable_after

    def fk(self, q):
        return np.eye(4)

    def ik(self, pose, seed):
        self.calls += 1
        if self.calls <= self.reachable_after:
            raise kinematics.UnreachablePoseError("out of reach", None)
        return np.full(7, 0.5)


def _body(arm):
    b = object.__new__(body_mod.Body)
    b.settings, b.camera_arm, b.view_q, b.rng = RobotSettings(), arm, np.zeros(7), np.random.default_rng(0)
    return b


def test_an_unreachable_recapture_pose_is_drawn_again():
    arm = _Arm(reachable_after=2)
    np.testing.assert_array_equal(_body(arm).recapture_q(), np.full(7, 0.5))
    assert arm.calls == 3


def test_when_no_draw_is_reachable_the_robot_looks_again_from_the_viewing_pose():
    arm = _Arm(reachable_after=10**6)
    b = _body(arm)
    q = b.recapture_q()
    np.testing.assert_array_equal(q, b.view_q)
    assert arm.calls == body_mod.RECAPTURE_DRAWS and q is not b.view_q
